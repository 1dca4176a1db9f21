# The two readings of this version side by side on soccer at paper scale, 10 seeds per
# condition, every evaluation placement (`repro ablate protocols/ablations/soccer-readings.yaml`):
# the ball actions (position, the default, or push) and the value recognition and attribution
# read (interpolated, the default, or binned). `default` is protocols/soccer.yaml itself and
# `push` protocols/soccer-push.yaml's protocol: their trials are those of results/soccer and
# results/soccer-push.
base: ../soccer.yaml
overrides: []
variants:
  default: []                                          # position, interpolated
  binned: [recognition.value=binned]
  push: [world.params.ball_actions=push, name=soccer-push]   # = protocols/soccer-push.yaml
  push_binned: [world.params.ball_actions=push, recognition.value=binned]   # repro 0.1
