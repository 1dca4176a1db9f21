# Sensitivity of observation's advantage to the share of each 15-episode loop spent watching
# (observe k, learn 15 - k; k = 0 is the self condition itself), soccer.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../soccer.yaml
# The readings of repro 0.1 (pushing ball actions, binned values) pinned, so these tables
# reproduce as committed (0.2's are compared in soccer-readings.yaml); other readings pinned
# to the defaults of docs/method.md (see soccer.yaml in this folder).
overrides: [learner.shared_hold=acting, world.params.ball_actions=push, recognition.value=binned,
            seeds=5, evaluation.placements=126, evaluation.demonstrations=1,
            learner.untried=self_loop, learner.action_hold=until_change,
            learner.eta_count=transition, observation.collapse_repeats=false,
            observation.show=null, learner.episode_steps=100]
variants:
  observe_3: ["conditions={self: [{learn: 15}], observation: [{observe: 3}, {learn: 12}]}"]
  observe_5: []
  observe_8: ["conditions={self: [{learn: 15}], observation: [{observe: 8}, {learn: 7}]}"]
x_label: "observation episodes per 15-episode loop"
x_values: {observe_3: 3, observe_5: 5, observe_8: 8}
