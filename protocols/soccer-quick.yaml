# The soccer pipeline end to end in a minute or two on 2 cores: the same method and world as
# soccer.yaml, with fewer episodes, seeds and evaluation placements. Shapes of curves, not
# conclusions: use soccer.yaml (make reproduce) for those.
name: soccer-quick
world:
  name: soccer
behaviors: [approach_ball, approach_goal, approach_teammate, shoot, pass]
conditions:
  self: [{learn: 15}]
  observation: [{observe: 5}, {learn: 10}]
evaluation:
  placements: 126       # every 4th of the 504 placements, spread over all cell combinations
  steps: 100
  demonstrations: 1
episodes: 150           # 10 loops, 11 evaluation points
seeds: 3
seed: 0
