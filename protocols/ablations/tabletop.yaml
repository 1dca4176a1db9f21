# Readings of the paper it leaves open, side by side on the tabletop world
# (`repro ablate protocols/ablations/tabletop.yaml`). 5 seeds per condition, every placement.
base: ../tabletop.yaml
overrides: [seeds=5, evaluation.demonstrations=1]
variants:
  default: []
  untried_zero: [learner.untried=zero]
  fixed_hold: [learner.action_hold=fixed]
  collapse_repeats: [observation.collapse_repeats=true]
