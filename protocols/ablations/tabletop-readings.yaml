# The value recognition and attribution read, on the tabletop (5 seeds per condition, every
# placement): interpolated between bin centres (the default) or of the bin.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../tabletop.yaml
overrides: [learner.shared_hold=acting, seeds=5]
variants:
  default: []
  binned: [recognition.value=binned]
