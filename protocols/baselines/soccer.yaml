# The closest prior methods beside the paper's, on soccer: 5 seeds per condition, success
# measured on every 4th evaluation placement (126 of 504); otherwise the paper-scale protocol.
# The reduced evaluation set keeps the three rules' 30 trials within a quarter of an hour on
# two cores (a full-set soccer trial under the positioning reading costs about 3 CPU-minutes,
# almost all of it greedy rollouts); the rules are compared with each other on the same
# placements, seeds and demonstrations. See tabletop.yaml in this folder.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../soccer.yaml
overrides: [learner.shared_hold=acting, seeds=5, evaluation.placements=126,
            "evaluation.recognizers=[value_rise, inverse_planning]"]
variants:
  paper: [learner.observation_rule=paper]                            # V' = max(V, eta^n V^o)
  implicit_imitation: [learner.observation_rule=implicit_imitation]  # Price & Boutilier 2003
  labelled: [learner.observation_rule=labelled]                      # told what it watched
