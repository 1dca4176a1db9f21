# The closest prior methods beside the paper's, on the tabletop at full scale
# (`make baselines`; `repro ablate` then `repro baselines` on this file). Each variant is one
# learning rule for the observation condition; learning alone (`self`) is the same in all.
# Both recognizers are measured at every evaluation point of every variant.
# Committed results ran under learner.shared_hold=acting, the reading before own became the
# default (docs/method.md, "Where a shared transition ends"); pinned so they rerun to
# the same bytes, to be rerun under own.
base: ../tabletop.yaml
overrides: [learner.shared_hold=acting, "evaluation.recognizers=[value_rise, inverse_planning]"]
variants:
  paper: [learner.observation_rule=paper]                            # V' = max(V, eta^n V^o)
  implicit_imitation: [learner.observation_rule=implicit_imitation]  # Price & Boutilier 2003
  labelled: [learner.observation_rule=labelled]                      # told what it watched
