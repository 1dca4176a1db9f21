# What the model buys on soccer, at paper scale: 10 seeds per condition, every evaluation
# placement; see tabletop.yaml in this folder. `model_based` is protocols/soccer.yaml itself, so
# its trials are those of results/soccer; the three learners are compared on identical
# placements, seeds and demonstrations.
base: ../soccer.yaml
overrides: []
compare_to: model_based
variants:
  model_based: [learner.kind=model_based]
  q_learning: [learner.kind=q_learning]
  dyna_q: [learner.kind=dyna_q]
