# The tabletop pipeline end to end in a minute or two on 2 cores (fewer episodes and seeds than
# tabletop.yaml; the full 81 evaluation placements, which are cheap here).
name: tabletop-quick
world:
  name: tabletop
behaviors: [red_to_magenta, red_to_cyan, blue_to_magenta, blue_to_cyan]
conditions:
  self: [{learn: 15}]
  observation: [{observe: 5}, {learn: 10}]
evaluation:
  placements: all
  steps: 60
  demonstrations: 1
episodes: 150
seeds: 3
seed: 0
