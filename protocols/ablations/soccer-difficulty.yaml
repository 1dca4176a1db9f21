# The paper's explanation of where observation pays, tested inside soccer.
# Random exploration is made rarer step by step (shorter learning episodes, a narrower goal
# mouth) under both readings of the ball actions, until it never shoots or passes on the
# evaluation set; every point is a study of 5 seeds per condition, 150 episodes and every 2nd
# evaluation placement (252 of 504). `repro ablate protocols/ablations/soccer-difficulty.yaml`,
# then `make investigation` draws soccer's own advantage-against-difficulty curve
# (results/difficulty/soccer-sweep.png) with each point's random-exploration success measured
# anew on these placements (soccer-sweep.csv). Evaluation rollouts stay 100 periods long.
base: ../soccer.yaml
overrides: [seeds=5, episodes=150, evaluation.placements=252, evaluation.demonstrations=1]
variants:
  push_100: [world.params.ball_actions=push, learner.episode_steps=100]
  push_30: [world.params.ball_actions=push, learner.episode_steps=30]
  push_15: [world.params.ball_actions=push, learner.episode_steps=15]
  position_100: [world.params.ball_actions=position, learner.episode_steps=100]
  position_30: [world.params.ball_actions=position, learner.episode_steps=30]
  position_20: [world.params.ball_actions=position, learner.episode_steps=20]
  # a 0.5 m goal mouth (shoot only; pass does not depend on the goal)
  push_narrow_30: [world.params.ball_actions=push, learner.episode_steps=30,
                   world.params.goal_low=1.75, world.params.goal_high=2.25]
