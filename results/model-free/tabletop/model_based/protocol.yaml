name: tabletop
world:
  name: tabletop
  params: {}
behaviors: [red_to_magenta, red_to_cyan, blue_to_magenta, blue_to_cyan]
learner:
  kind: model_based
  observation_rule: paper
  gamma: 0.9
  epsilon: 0.2
  eta: 0.9
  eta_count: transition
  untried: self_loop
  action_hold: until_change
  max_hold: 10
  shared_hold: own
  plan_every: episode
  bins: null
  ranges: {}
  episode_steps: 60
  tol: 1.0e-08
  implicit_imitation: {c: 1.0}
  q_learning: {alpha: 0.1}
  dyna_q: {alpha: 0.1, planning_steps: 10}
recognition:
  method: value_rise
  value: interpolated
  beta: 0.1
  g0: 0.5
  threshold: 0.7
  inverse_planning: {beta: 20.0, switch: 0.05, floor: 0.001}
  answer: rewarded
observation: {show: null, expert_noise: 0.1, tail: 3, collapse_repeats: false, demonstrations: null,
  demonstrations_sha256: null, attribution_cutoff: 0.7}
evaluation:
  placements: all
  steps: 60
  demonstrations: 2
  recognizers: []
conditions:
  self:
  - {learn: 15}
  observation:
  - {observe: 5}
  - {learn: 10}
episodes: 300
seeds: 10
seed: 0
