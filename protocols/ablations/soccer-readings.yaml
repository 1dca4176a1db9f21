# The two readings of this version side by side on soccer, 5 seeds per condition, every 4th
# evaluation placement (`repro ablate protocols/ablations/soccer-readings.yaml`): the ball
# actions (position, the default, or push) and the value recognition and attribution read
# (interpolated, the default, or binned).
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../soccer.yaml
overrides: [learner.shared_hold=acting, seeds=5, evaluation.placements=126]
variants:
  default: []                                          # position, interpolated
  binned: [recognition.value=binned]
  push: [world.params.ball_actions=push]
  push_binned: [world.params.ball_actions=push, recognition.value=binned]   # repro 0.1
