# Sensitivity of observation's advantage to the share of each 15-episode loop spent watching
# (observe k, learn 15 - k), tabletop.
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
  observe_3: ["conditions={self: [{learn: 15}], observation: [{observe: 3}, {learn: 12}]}"]
  observe_5: []
  observe_8: ["conditions={self: [{learn: 15}], observation: [{observe: 8}, {learn: 7}]}"]
x_label: "observation episodes per 15-episode loop"
x_values: {observe_3: 3, observe_5: 5, observe_8: 8}
