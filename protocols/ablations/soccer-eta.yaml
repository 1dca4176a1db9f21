# Sensitivity of observation's advantage to eta (V' = max(V, eta^n V^o)), soccer.
base: ../soccer.yaml
# At paper scale (10 seeds per condition, every evaluation placement), under the readings of
# repro 0.1 (pushing ball actions, binned values; 0.2's are compared in soccer-readings.yaml),
# other readings pinned to the defaults of docs/method.md (see soccer.yaml in this folder).
overrides: [world.params.ball_actions=push, recognition.value=binned,
            learner.untried=self_loop, learner.action_hold=until_change,
            learner.eta_count=transition, observation.collapse_repeats=false,
            observation.show=null, learner.episode_steps=100]
variants:
  eta_0.5: [learner.eta=0.5]
  eta_0.7: [learner.eta=0.7]
  eta_0.9: [learner.eta=0.9]                    # the default
  eta_1.0: [learner.eta=1.0]
x_label: "eta (V' = max(V, eta^n V^o))"
x_values: {eta_0.5: 0.5, eta_0.7: 0.7, eta_0.9: 0.9, eta_1.0: 1.0}
