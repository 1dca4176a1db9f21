# repro 0.1's reading of the tabletop experiment (recognition and attribution read the binned
# value); everything else as ../tabletop.yaml.
name: tabletop
world:
  name: tabletop
behaviors: [red_to_magenta, red_to_cyan, blue_to_magenta, blue_to_cyan]
learner:
  episode_steps: 60
  shared_hold: acting     # 0.1 recorded the acting module's hold for every module
recognition:
  value: binned
evaluation:
  placements: all
  steps: 60
  demonstrations: 2
episodes: 300
seeds: 10
seed: 0
