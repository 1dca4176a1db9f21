# What the model buys: the paper's model-based modules against model-free learners on the same
# binned states, actions, holds, epsilon and gamma, at full scale (`make model-free`). Under a
# model-free learner observation enters as potential-based shaping with V^o.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../tabletop.yaml
overrides: [learner.shared_hold=acting]
compare_to: model_based
variants:
  model_based: [learner.kind=model_based]
  q_learning: [learner.kind=q_learning]
  dyna_q: [learner.kind=dyna_q]
