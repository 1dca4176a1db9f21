# What the model buys on soccer: 5 seeds per condition, success measured on every 4th
# evaluation placement (126 of 504), otherwise the paper-scale protocol; see tabletop.yaml in
# this folder. The reduced evaluation set keeps the 30 trials within about 20 minutes on two
# cores (a full-set soccer trial costs 3-5 CPU-minutes, almost all of it greedy rollouts); the
# three learners are compared on identical placements, seeds and demonstrations.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../soccer.yaml
overrides: [learner.shared_hold=acting, seeds=5, evaluation.placements=126]
compare_to: model_based
variants:
  model_based: [learner.kind=model_based]
  q_learning: [learner.kind=q_learning]
  dyna_q: [learner.kind=dyna_q]
