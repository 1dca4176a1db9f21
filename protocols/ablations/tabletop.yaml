# Readings of the paper it leaves open, side by side on the tabletop world
# (`repro ablate protocols/ablations/tabletop.yaml`). 5 seeds per condition, every placement.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../tabletop.yaml
# The value reading of repro 0.1 (binned) pinned, so these tables reproduce as committed;
# 0.2's default (interpolated) is compared in tabletop-readings.yaml. Other readings pinned
# to the defaults of docs/method.md (see soccer.yaml in this folder).
overrides: [learner.shared_hold=acting, recognition.value=binned,
            seeds=5, evaluation.demonstrations=1,
            learner.untried=self_loop, learner.action_hold=until_change,
            learner.eta_count=transition, observation.collapse_repeats=false,
            observation.show=null, learner.episode_steps=60]
variants:
  default: []
  untried_zero: [learner.untried=zero]
  fixed_hold: [learner.action_hold=fixed]
  collapse_repeats: [observation.collapse_repeats=true]
  gamma_0.95: [learner.gamma=0.95]
  bins_15: [learner.bins=15]                     # coarser states: 15 bins per variable, not 30
