# repro 0.1's reading of the soccer experiment, kept to compare with 0.2's defaults: the ball
# actions push the ball all the way, and recognition and attribution read the binned value.
# Everything else as ../soccer.yaml. With these pinned, this version reproduces 0.1's tables
# (results/v0.1/README.md says how that was checked).
name: soccer
world:
  name: soccer
  params: {ball_actions: push}
behaviors: [approach_ball, approach_goal, approach_teammate, shoot, pass]
learner:
  episode_steps: 100
  shared_hold: acting     # 0.1 recorded the acting module's hold for every module
recognition:
  value: binned
evaluation:
  placements: all
  steps: 100
  demonstrations: 2
episodes: 300
seeds: 10
seed: 0
