# The closest prior methods beside the paper's, on soccer, at paper scale: 10 seeds per
# condition, every evaluation placement, and inverse planning recognizing beside the value rise;
# the rules are compared with each other on the same placements, seeds and demonstrations
# (`repro baselines protocols/baselines/soccer.yaml`). See tabletop.yaml in this folder.
base: ../soccer.yaml
overrides: ["evaluation.recognizers=[value_rise, inverse_planning]"]
variants:
  paper: [learner.observation_rule=paper]                            # V' = max(V, eta^n V^o)
  implicit_imitation: [learner.observation_rule=implicit_imitation]  # Price & Boutilier 2003
  labelled: [learner.observation_rule=labelled]                      # told what it watched
