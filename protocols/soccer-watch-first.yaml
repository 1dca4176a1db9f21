# Watch first, then learn alone: the paper's real-robot experiment (Takahashi, Tamura & Asada,
# section III-D). A person showed shooting and passing five times each, then the robot learned
# by itself. Here the ten demonstrations are a committed file, watched once at the start of the
# `observation` condition; after them the learner only practises. `self` learns alone throughout.
#
# The file, soccer-watch-first.jsonl, is the scripted expert (noise 0.1) from evaluation
# placements 0, 100, 200, 300 and 400 of each behavior, all five reaching the goal:
#   repro demonstrate soccer shoot --seed 0 --out shoot.jsonl
#   repro demonstrate soccer pass --seed 0 --out pass.jsonl
#   awk 'FNR <= 500 && FNR % 100 == 1' shoot.jsonl pass.jsonl > protocols/soccer-watch-first.jsonl
# A file recorded with `repro play soccer --behavior shoot --out FILE` is read the same way.
name: soccer-watch-first
world:
  name: soccer
  params: {}
behaviors: [shoot, pass]   # what the person showed and the robot then learned
learner:
  gamma: 0.9
  epsilon: 0.2
  eta: 0.9
  eta_count: transition
  untried: self_loop
  action_hold: until_change
  max_hold: 10
  shared_hold: own
  plan_every: episode
  episode_steps: 100
recognition:
  beta: 0.1
  g0: 0.5
  threshold: 0.7
observation:
  demonstrations: soccer-watch-first.jsonl   # relative to this file; each watched once
  tail: 3
conditions:
  self: [{learn: 15}]
  observation: [{observe: 10, once: true}, {learn: 15}]   # evaluated at 0, 25, 40, ..., 295, 300
evaluation:
  placements: all
  steps: 100
  demonstrations: 2
episodes: 300
seeds: 10
seed: 0
