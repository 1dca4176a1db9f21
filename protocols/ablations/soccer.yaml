# Readings of the paper that it leaves open, each run side by side on the soccer world
# (`repro ablate protocols/ablations/soccer.yaml`, or `make ablations`), at paper scale: 10
# seeds per condition, every evaluation placement.
base: ../soccer.yaml
# The readings varied below are pinned here to the defaults of docs/method.md, and the ball
# actions and value reading to those of repro 0.1 (push, binned; their 0.2 defaults are compared
# in soccer-readings.yaml), so every variant differs from `default` in exactly one reading.
overrides: [world.params.ball_actions=push, recognition.value=binned,
            learner.untried=self_loop, learner.action_hold=until_change,
            learner.eta_count=transition, observation.collapse_repeats=false,
            observation.show=null, learner.episode_steps=100]
variants:
  default: []
  untried_zero: [learner.untried=zero]          # never-tried actions valued 0, not as a stay
  fixed_hold: [learner.action_hold=fixed]        # one control period per decision
  eta_count_pair: [learner.eta_count=pair]       # n = N(s, a)
  collapse_repeats: [observation.collapse_repeats=true]   # observed chain on the held-action scale
  show_shoot_pass: ["observation.show=[shoot, pass]"]     # the demonstrator shows only the hard ones
  short_episodes: [learner.episode_steps=50]     # harder for random exploration
  gamma_0.95: [learner.gamma=0.95]              # a longer horizon
  bins_7: [learner.bins=7]                       # coarser states: 7 bins per variable, not 11
  # a harder task for random exploration: a 0.5 m goal mouth, not 1.4 m (random shooting
  # success 0.15 instead of 0.28; the expert still scores from 85% of the placements)
  narrow_goal: [world.params.goal_low=1.75, world.params.goal_high=2.25]
