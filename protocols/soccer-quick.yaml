# The soccer pipeline end to end in about a minute on 2 cores: the same method and world as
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
  placements: 63        # every 8th of the 504 placements, spread over all cell combinations
  steps: 100
  demonstrations: 1
episodes: 90            # 6 loops, 7 evaluation points
seeds: 2
seed: 0
