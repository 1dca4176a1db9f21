"""The learning core: planning, quantization, behavior modules, recognition, observation.

Imports nothing of the worlds: a world is seen only as state-variable vectors, goal flags and
action indices. Importing it registers every member of the learning core's families (each
module registers the members it defines), so no registry is seen half filled.
"""

from repro.learning.module import BehaviorModule

# isort: split
# after module.py, so that the paper's model_based leads learner.kind's lists
from repro.learning import model_free  # noqa: F401 - registers q_learning and dyna_q
from repro.learning.observation import ObservationHistory, observe_trajectory_rewards
from repro.learning.planning import evaluate_chain, value_iteration
from repro.learning.quantizer import Quantizer
from repro.learning.recognition import period_rate, reliability, time_above

__all__ = [
    "BehaviorModule",
    "ObservationHistory",
    "Quantizer",
    "evaluate_chain",
    "observe_trajectory_rewards",
    "period_rate",
    "reliability",
    "time_above",
    "value_iteration",
]
