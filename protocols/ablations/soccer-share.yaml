# Sensitivity of observation's advantage to the share of each 15-episode loop spent watching
# (observe k, learn 15 - k; k = 0 is the self condition itself), soccer.
base: ../soccer.yaml
# At paper scale (10 seeds per condition, every evaluation placement), under the readings of
# repro 0.1 (pushing ball actions, binned values; 0.2's are compared in soccer-readings.yaml),
# other readings pinned to the defaults of docs/method.md (see soccer.yaml in this folder).
overrides: [world.params.ball_actions=push, recognition.value=binned,
            learner.untried=self_loop, learner.action_hold=until_change,
            learner.eta_count=transition, observation.collapse_repeats=false,
            observation.show=null, learner.episode_steps=100]
variants:
  observe_3: ["conditions={self: [{learn: 15}], observation: [{observe: 3}, {learn: 12}]}"]
  observe_5: []
  observe_8: ["conditions={self: [{learn: 15}], observation: [{observe: 8}, {learn: 7}]}"]
x_label: "observation episodes per 15-episode loop"
x_values: {observe_3: 3, observe_5: 5, observe_8: 8}
