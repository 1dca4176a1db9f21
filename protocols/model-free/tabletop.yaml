# What the model buys: the paper's model-based modules against model-free learners on the same
# binned states, actions, holds, epsilon and gamma, at full scale (`make model-free`). Under a
# model-free learner observation enters as potential-based shaping with V^o. `model_based` is
# protocols/tabletop.yaml itself, so its trials are those of results/tabletop.
base: ../tabletop.yaml
overrides: []
compare_to: model_based
variants:
  model_based: [learner.kind=model_based]
  q_learning: [learner.kind=q_learning]
  dyna_q: [learner.kind=dyna_q]
