# The grid world of the paper's Fig. 4 (Takahashi, Tamura & Asada, section II-C): an agent moves
# one cell a step on a walled 9 x 7 grid; behavior `top` is paid only at the top centre cell
# (Fig. 4's goal), `left` and `right` at the middles of the side walls. The paper's protocol
# (section III-A) in seconds: learning alone against watching and learning, with the paper's
# recognizer and two others measured on the same test demonstrations:
#   repro run protocols/grid.yaml --out results/grid   (about 20 s on 2 cores)
#   repro fig4 results/grid                              (Fig. 4 and the table per kind of path)
name: grid
world:
  name: grid            # the world's Params (repro/worlds/grid.py)
  params:
    width: 9
    height: 7
    expert: optimal     # the demonstrator: one of the many optimal policies
behaviors: [top, left, right]
learner:
  gamma: 0.9
  epsilon: 0.2
  eta: 0.9
  untried: self_loop
  action_hold: until_change
  max_hold: 10
  plan_every: episode
  episode_steps: 40     # moves per learning episode
recognition:
  method: value_rise    # the paper's rise of value
  value: binned         # one bin per cell
  beta: 0.1
  g0: 0.5
  threshold: 0.7
observation:
  expert_noise: 0.1
  tail: 3
conditions:
  self: [{learn: 15}]
  observation: [{observe: 5}, {learn: 10}]
evaluation:
  placements: all       # the 60 cells that are no goal
  steps: 40
  demonstrations: 4     # expert demonstrations per behavior in the recognition test set
  recognizers: [inverse_planning, action_matching]   # also measured, in their own columns
episodes: 150
seeds: 10
seed: 0
