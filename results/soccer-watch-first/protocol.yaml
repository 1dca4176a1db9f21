name: soccer-watch-first
world:
  name: soccer
  params: {}
behaviors: [shoot, pass]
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
  episode_steps: 100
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
observation: {show: null, expert_noise: 0.1, tail: 3, collapse_repeats: false, demonstrations: /work/main/protocols/soccer-watch-first.jsonl,
  demonstrations_sha256: 59b2b7e24512d5c5e1a84d76162cfedfe72ed18940b4d1a7c94ceacec07783ae,
  attribution_cutoff: 0.7}
evaluation:
  placements: all
  steps: 100
  demonstrations: 2
  recognizers: []
conditions:
  self:
  - {learn: 15}
  observation:
  - {observe: 10, once: true}
  - {learn: 15}
episodes: 300
seeds: 10
seed: 0
