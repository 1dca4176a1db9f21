"""The protocol's schema: every key with its default, range and meaning, as typed frozen
pydantic models (``Protocol`` and its parts), and the protocol's identity. Parsing a YAML file
into them, with every fault located at its line, is ``repro.pipeline.protocol``."""

from __future__ import annotations

import hashlib
import importlib
import json
import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    field_validator,
    model_validator,
)

from repro.errors import ReproError
from repro.schema import RECOGNITION_THRESHOLD


def _as_tuple(v: Any) -> Any:
    return tuple(v) if isinstance(v, list) else v


Tup = Annotated[tuple[str, ...], BeforeValidator(_as_tuple)]
Range = Annotated[tuple[float, float], BeforeValidator(_as_tuple)]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class WorldSpec(_Model):
    """Which world, and overrides of its ``Params`` (see the world's class docstring)."""

    name: str
    params: dict[str, Any] = Field(default_factory=dict)

    @field_validator("name")
    @classmethod
    def _registered(cls, v: str) -> str:
        from repro.worlds import world_names

        if v not in world_names():
            raise ValueError(f"unknown world {v!r} (known: {', '.join(world_names())})")
        return v


def _member_of(registry_path: str):
    """A validator: the value must be a registered member of the registry at
    ``module:NAME`` (imported when first used, so the registries fill themselves)."""

    def check(v: str) -> str:
        module, name = registry_path.split(":")
        registry = getattr(importlib.import_module(module), name)
        if v not in registry:
            raise ValueError(f"unknown value {v!r} (known: {', '.join(registry.names())})")
        return v

    return AfterValidator(check)


LearnerKind = Annotated[str, _member_of("repro.learning.learners:LEARNER_KINDS")]
ObservationRule = Annotated[str, _member_of("repro.learning.observation:OBSERVATION_RULES")]
RecognitionMethod = Annotated[str, _member_of("repro.learning.recognizers:RECOGNIZERS")]
ValueReading = Annotated[str, _member_of("repro.learning.recognizers:VALUE_READINGS")]
AnswerRule = Annotated[str, _member_of("repro.learning.answers:ANSWERS")]
SharedHold = Annotated[str, _member_of("repro.learning.sharing:SHARED_HOLDS")]


class QLearningSpec(_Model):
    """Settings of ``learner.kind: q_learning``."""

    alpha: float = Field(0.1, gt=0, le=1, description="learning rate of the Q update")


class DynaQSpec(_Model):
    """Settings of ``learner.kind: dyna_q``."""

    alpha: float = Field(0.1, gt=0, le=1, description="learning rate of every Q backup")
    planning_steps: int = Field(10, ge=0, le=10000,
                                description="model backups per real step")


class ImplicitImitationSpec(_Model):
    """Settings of ``learner.observation_rule: implicit_imitation`` (Price & Boutilier 2003)."""

    c: float = Field(1.0, ge=0, le=10, description="confidence: the demonstrator's term enters "
                     "a backup only where its mean minus c standard deviations beats the own "
                     "term's mean plus c standard deviations")


class LearnerSpec(_Model):
    """The learner (docs/method.md: behavior modules, planning, learning by observation)."""

    kind: LearnerKind = Field("model_based", description="what learns: the paper's model-based "
                              "modules, or a model-free learner on the same binned states")
    observation_rule: ObservationRule = Field(
        "paper", description="how watched demonstrations enter learning")

    gamma: float = Field(0.9, gt=0, lt=1, description="discount factor (below 1: value "
                         "iteration converges)")
    epsilon: float = Field(0.2, ge=0, le=1, description="exploration rate while learning")
    eta: float = Field(0.9, gt=0, le=1, description="weight base of V^o: eta^n")
    eta_count: Literal["transition", "pair", "state"] = "transition"
    untried: Literal["self_loop", "zero"] = "self_loop"
    action_hold: Literal["until_change", "fixed"] = "until_change"
    max_hold: int = Field(10, ge=1, le=1000, description="control periods an action is held")
    shared_hold: SharedHold = Field(
        "own", description="what a module that did not choose the action records of a hold: "
        "a transition wherever its own hold would have ended (own: its state changes, its "
        "goal, max_hold periods), or the acting module's hold as one transition (acting)")
    plan_every: Literal["episode", "step"] = "episode"
    bins: int | dict[str, int] | None = Field(
        None, description="bins per variable: one number for all, or per variable name"
    )
    ranges: dict[str, Range] = Field(default_factory=dict, description="[low, high] per variable")
    episode_steps: int | None = Field(
        None, ge=1, le=100000, description="control periods per learning episode"
    )
    tol: float = Field(1e-8, gt=0, le=0.1, description="value-iteration tolerance")
    implicit_imitation: ImplicitImitationSpec = Field(default_factory=ImplicitImitationSpec)
    q_learning: QLearningSpec = Field(default_factory=QLearningSpec)
    dyna_q: DynaQSpec = Field(default_factory=DynaQSpec)

    def module_options(self) -> dict[str, Any]:
        """Keyword arguments for the modules of ``kind`` (each kind's factory keeps its own)."""
        own = {"q_learning": self.q_learning, "dyna_q": self.dyna_q}.get(self.kind)
        return {"gamma": self.gamma, "eta": self.eta, "eta_count": self.eta_count,
                "untried": self.untried, "tol": self.tol,
                **(own.model_dump() if own is not None else {})}

    def rule_options(self) -> dict[str, Any]:
        """Settings of the chosen observation rule."""
        own = {"implicit_imitation": self.implicit_imitation}.get(self.observation_rule)
        return own.model_dump() if own is not None else {}


class InversePlanningSpec(_Model):
    """Settings of ``recognition.method: inverse_planning`` (Baker, Saxe & Tenenbaum 2009)."""

    beta: float = Field(20.0, gt=0, le=1e4, description="rationality of the Boltzmann policy "
                        "exp(beta Q): Q differences between actions are of order 0.05 here, "
                        "so 20 makes a better action about e times as likely")
    switch: float = Field(0.05, ge=0, le=1, description="probability per step that the "
                          "demonstrator changes its goal")
    floor: float = Field(1e-3, gt=0, le=1, description="likelihood of a state change the "
                         "module's own model has never seen")


class RecognitionSpec(_Model):
    """Recognition of a watched behavior (docs/method.md, "Recognition")."""

    method: RecognitionMethod = Field(
        "value_rise", description="the recognizer: the paper's rise of value, or another")
    value: ValueReading = Field(
        "interpolated", description="the value a module reads at the demonstrator's state: "
        "interpolated between bin centres, or of its bin (binned)")
    beta: float = Field(0.1, gt=0, le=1, description="step of the reliability g (value_rise, "
                        "action_matching)")
    g0: float = Field(0.5, ge=0, le=1, description="g at the first step (value_rise, "
                      "action_matching)")
    threshold: float = Field(RECOGNITION_THRESHOLD, ge=0, le=1,
                             description="a behavior is recognized while g is above this")
    inverse_planning: InversePlanningSpec = Field(default_factory=InversePlanningSpec)
    answer: AnswerRule = Field(
        "rewarded", description="the rule that names one behavior per demonstration "
        "(metrics.csv's recognition_answer_accuracy, repro recognize, repro play, repro "
        "answers): rewarded, period_rate or final")

    def options(self, method: str) -> dict[str, Any]:
        """Settings of recognizer ``method``."""
        if method in ("value_rise", "action_matching"):
            return {"beta": self.beta, "g0": self.g0}
        return {"inverse_planning": self.inverse_planning}[method].model_dump()


class ObservationSpec(_Model):
    """What the demonstrator shows in observation episodes (paper §III-A;
    docs/method.md#the-trial-protocol)."""

    show: Tup | None = Field(None, description="behaviors shown; default: all protocol behaviors")
    expert_noise: float = Field(0.1, ge=0, le=1)
    tail: int = Field(3, ge=0, le=100, description="periods watched after the demonstrator stops")
    collapse_repeats: bool = Field(
        False, description="count observed transitions only where the state changes, as the "
        "learner's own steps are with action_hold: until_change")
    demonstrations: str | None = Field(
        None, description="a demonstration file (JSON Lines, relative to the protocol file or "
        "absolute) watched instead of the scripted expert, in a seeded shuffled cycle")
    demonstrations_sha256: str | None = Field(
        None, description="content hash of the demonstration file, filled in when loaded")
    attribution_cutoff: float = Field(
        RECOGNITION_THRESHOLD, ge=0, le=1, description="a watched trajectory teaches a module "
        "that did not see its goal reached when the module's recognition period rate on it "
        "is at least this")


class EvaluationSpec(_Model):
    """Evaluation points: success over placements, recognition of fixed demonstrations."""

    placements: int | Literal["all"] = Field(
        "all", description="'all', or a number k: every placement whose index is a multiple "
        "of ceil(total / k), a fixed spread-out subset"
    )
    steps: int | None = Field(None, ge=1, le=100000, description="control periods per rollout")
    demonstrations: int = Field(2, ge=1, le=1000, description="expert demonstrations per "
                                "behavior (with none, recognition would read 0, unmeasured)")
    recognizers: Annotated[tuple[RecognitionMethod, ...], BeforeValidator(_as_tuple)] = Field(
        (), description="recognizers also measured on the test demonstrations at every "
        "evaluation point, each into columns <method>_performance, _period_rate, _accuracy, "
        "_latency of metrics.csv")


class Phase(_Model):
    """One phase of a condition's loop: ``{learn: N}`` or ``{observe: N}``; with ``once: true``
    (``{observe: 10, once: true}``) it runs in the first pass of the loop only (watch first,
    then learn: the paper's section III-D)."""

    kind: Literal["learn", "observe"]
    episodes: int = Field(ge=1, le=100000)
    once: bool = Field(False, description="run in the first pass of the loop only")

    @model_validator(mode="before")
    @classmethod
    def _from_mapping(cls, v: Any) -> Any:
        if isinstance(v, Mapping):
            kinds = [k for k in v if k in ("learn", "observe")]
            if len(kinds) == 1 and set(v) <= {kinds[0], "once"}:
                return {"kind": kinds[0], "episodes": v[kinds[0]],
                        **({"once": v["once"]} if "once" in v else {})}
            if set(v) <= {"kind", "episodes", "once"}:
                return v
        raise ValueError("a phase is a mapping with one key, 'learn: N' or 'observe: N' "
                         "(and optionally 'once: true')")


def _default_conditions() -> dict[str, tuple[Phase, ...]]:
    return {
        "self": (Phase(kind="learn", episodes=15),),
        "observation": (Phase(kind="observe", episodes=5), Phase(kind="learn", episodes=10)),
    }


Phases = Annotated[tuple[Phase, ...], BeforeValidator(_as_tuple)]


class Protocol(_Model):
    """A whole experiment: the paper's §III-A protocol (docs/method.md#the-trial-protocol). Every
    field has a default except the world."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    world: WorldSpec
    behaviors: Tup | None = Field(None, description="behaviors learned; default: all of the world")
    learner: LearnerSpec = Field(default_factory=LearnerSpec)
    recognition: RecognitionSpec = Field(default_factory=RecognitionSpec)
    observation: ObservationSpec = Field(default_factory=ObservationSpec)
    evaluation: EvaluationSpec = Field(default_factory=EvaluationSpec)
    conditions: dict[str, Phases] = Field(default_factory=_default_conditions)
    episodes: int = Field(300, ge=1, le=1000000, description="episodes of either kind per trial")
    seeds: int = Field(10, ge=1, le=10000, description="trials per condition")
    seed: int = Field(0, ge=0, lt=2**63, description="root seed of all randomness")

    @model_validator(mode="after")
    def _check_names(self) -> Protocol:
        from repro.worlds import make_world  # the world's own names are the source of truth

        world = make_world(self.world.name, self.world.params)
        known = [b.name for b in world.behaviors]
        variables = [v.name for v in world.variables]
        for field, names in (("behaviors", self.behaviors), ("observation.show",
                             self.observation.show)):
            if names is not None and not names:
                raise _KeyError(field, "an empty list; leave the key out for all behaviors")
        k = self.evaluation.placements
        total = len(world.evaluation_placements("learner"))
        if k != "all" and not 1 <= k <= total:
            raise _KeyError("evaluation.placements", f"must be 'all' or 1..{total} (the "
                            f"placements world {self.world.name!r} has; got {k})")
        for field, names in (("behaviors", self.behaviors), ("observation.show",
                             self.observation.show)):
            for i, b in enumerate(names or ()):
                if b not in known:
                    raise _KeyError(f"{field}.{i}", f"unknown behavior {b!r} of world "
                                    f"{self.world.name!r} (known: {', '.join(known)})")
            if names is not None and len(set(names)) != len(names):
                raise _KeyError(field, "a behavior is listed twice")
        for key in (self.learner.bins if isinstance(self.learner.bins, dict) else {}):
            if key not in variables:
                raise _KeyError(f"learner.bins.{key}", f"unknown state variable (known: "
                                f"{', '.join(variables)})")
        for key, (lo, hi) in self.learner.ranges.items():
            if key not in variables:
                raise _KeyError(f"learner.ranges.{key}", f"unknown state variable (known: "
                                f"{', '.join(variables)})")
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise _KeyError(f"learner.ranges.{key}", "low and high must be finite")
            if not lo < hi:
                raise _KeyError(f"learner.ranges.{key}", "low must be below high")
        bins = self.learner.bins
        for key, n in (bins.items() if isinstance(bins, dict) else [("", bins)]):
            if n is not None and not 1 <= n <= 1000:
                raise _KeyError(f"learner.bins{'.' + key if key else ''}", "bins must be 1..1000")
        if self.learner.observation_rule == "implicit_imitation" and (
                self.learner.kind != "model_based"):
            raise _KeyError("learner.observation_rule", "implicit_imitation augments the "
                            "backup of a model: it needs learner.kind: model_based")
        if not self.conditions:
            raise _KeyError("conditions", "at least one condition is needed")
        for cname, phases in self.conditions.items():
            if not phases:
                raise _KeyError(f"conditions.{cname}", "a condition needs at least one phase")
            if all(p.once for p in phases):
                raise _KeyError(f"conditions.{cname}", "every phase is 'once: true'; the loop "
                                "needs a phase that repeats")
            if not all(c.isalnum() or c in "_-" for c in cname):
                raise _KeyError(f"conditions.{cname}", "condition names are letters, digits, _ -")
        return self

    _recorded: tuple = PrivateAttr(default=())

    def recorded_demonstrations(self) -> tuple:
        """The demonstrations of ``observation.demonstrations``, read and validated when the
        protocol was loaded (``load_protocol``), so a trial does no file input."""
        if self.observation.demonstrations is not None and not self._recorded:
            raise ReproError("the demonstration file was not loaded; load the protocol with "
                             "load_protocol", self.observation.demonstrations)
        return self._recorded

    # Derived views the rest of the code uses, so nothing re-reads raw settings.
    def behavior_names(self) -> tuple[str, ...]:
        """The behaviors learned, in the world's order when not given."""
        if self.behaviors is not None:
            return self.behaviors
        from repro.worlds import make_world

        return tuple(b.name for b in make_world(self.world.name, self.world.params).behaviors)

    def shown_behaviors(self) -> tuple[str, ...]:
        """What the demonstrator shows in observation episodes."""
        return self.observation.show if self.observation.show is not None else (
            self.behavior_names())

    def to_data(self) -> dict[str, Any]:
        """The resolved protocol as plain data (lists, dicts), every default filled in."""
        data = self.model_dump(mode="json")
        data["conditions"] = {
            # `once` is written only where true, so protocols without it keep their identity
            c: [{p["kind"]: p["episodes"], **({"once": True} if p["once"] else {})}
                for p in phases]
            for c, phases in data["conditions"].items()
        }
        return data

    def to_yaml(self) -> str:
        """The resolved protocol as YAML text (stable key order)."""
        return yaml.safe_dump(self.to_data(), sort_keys=False, default_flow_style=None)

    def identity(self) -> str:
        """A hash of everything that determines a trial's result. ``seeds`` (how many trials)
        is excluded: trial k is the same whatever the count, so a run can be extended. The
        package version is included: trials saved by another version are not resumed."""
        from repro import __version__

        data = self.to_data()
        data.pop("seeds")
        # A recorded file is identified by its content, not by where it lies.
        data["observation"].pop("demonstrations")
        # The answer rule decides recognition_answer_accuracy, so another rule is another
        # identity; at its default it is left out, so protocols that do not name it keep the
        # identity they had before that column existed.
        if data["recognition"]["answer"] == RecognitionSpec.model_fields["answer"].default:
            data["recognition"].pop("answer")
        # Left out where it is the reading every result before own became the default used,
        # so those results keep their identity under a protocol that pins it.
        if data["learner"]["shared_hold"] == "acting":
            data["learner"].pop("shared_hold")
        data["repro_version"] = __version__
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


class _KeyError(ValueError):
    """A validation fault located at a dotted key path (turned into FILE:LINE: key: msg)."""

    def __init__(self, key: str, message: str):
        self.key, self.message = key, message
        super().__init__(message)


# ---------------------------------------------------------------------------------------------
# Safe YAML with line numbers
