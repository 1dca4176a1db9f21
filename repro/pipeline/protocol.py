"""The protocol file: YAML parsed safely, validated into typed frozen objects (pydantic v2).

Every fault becomes one ``ReproError`` line ``FILE:LINE: key.path: what is wrong``. The loader
refuses what YAML allows but a protocol never needs: aliases (no alias bombs), duplicate keys,
tags that would build Python objects, deep nesting, huge files, text that is not UTF-8.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import importlib
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from repro.errors import ReproError, ReproErrors
from repro.schema import RECOGNITION_THRESHOLD

MAX_BYTES = 1 << 20  # a protocol is a page of settings; anything larger is a mistake
MAX_DEPTH = 12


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
        "(repro recognize, repro play, repro answers): rewarded, period_rate or final")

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
        # The answer rule names demonstrations for a reader (repro recognize, play, answers);
        # no trial row depends on it.
        data["recognition"].pop("answer")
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


class _Loader(yaml.SafeLoader):
    """SafeLoader that refuses aliases and duplicate keys and records each key's line."""


def _compose_node(self, parent, index):
    if self.check_event(yaml.AliasEvent):
        event = self.peek_event()
        raise yaml.MarkedYAMLError(
            None, None, "aliases (*name) are not allowed in a protocol", event.start_mark
        )
    return yaml.SafeLoader.compose_node(self, parent, index)


_Loader.compose_node = _compose_node
# YAML 1.1 reads 1e-9 (no dot) as text; YAML 1.2 and every user read it as a number.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _line_map(node: yaml.Node, path: tuple[str, ...], out: dict, depth: int = 0) -> None:
    if depth > MAX_DEPTH:
        raise yaml.MarkedYAMLError(None, None, f"nested deeper than {MAX_DEPTH} levels",
                                   node.start_mark)
    out[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen = set()
        for k, v in node.value:
            if not isinstance(k, yaml.ScalarNode):
                raise yaml.MarkedYAMLError(None, None, "keys must be plain names", k.start_mark)
            if k.value in seen:
                raise yaml.MarkedYAMLError(None, None, f"duplicate key {k.value!r}", k.start_mark)
            seen.add(k.value)
            out[(*path, k.value)] = k.start_mark.line + 1
            _line_map(v, (*path, k.value), out, depth + 1)
            out[(*path, k.value)] = k.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _line_map(v, (*path, str(i)), out, depth + 1)


def _parse_yaml(text: str, where: str) -> tuple[Any, dict]:
    try:
        loader = _Loader(text)
    except yaml.reader.ReaderError as exc:
        line = text[: max(exc.position, 0)].count("\n") + 1
        raise ReproError(f"YAML: character {exc.character!r} is not allowed", f"{where}:{line}"
                         ) from None
    try:
        node = loader.get_single_node()
        if node is None:
            raise ReproError("the file is empty (expected a mapping of protocol keys)", where)
        lines: dict = {}
        _line_map(node, (), lines)
        data = loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = exc.problem or exc.context or "invalid YAML"
        if "could not determine a constructor" in str(exc):
            tag = str(exc).split("tag")[-1].split()[0]
            problem = f"tag {tag} is not allowed (plain values only)"
        raise ReproError(f"YAML: {problem}", f"{where}{line}") from None
    except yaml.reader.ReaderError as exc:
        line = text[: max(exc.position, 0)].count("\n") + 1
        raise ReproError(f"YAML: character {exc.character!r} is not allowed", f"{where}:{line}"
                         ) from None
    except yaml.YAMLError as exc:
        raise ReproError(f"YAML: {' '.join(str(exc).split())}", where) from None
    except RecursionError:
        raise ReproError(f"YAML: nested deeper than {MAX_DEPTH} levels", where) from None
    finally:
        loader.dispose()
    return data, lines


# ---------------------------------------------------------------------------------------------
# Loading, overrides, errors


def _located(lines: dict, key: tuple[str, ...]) -> int | None:
    for n in range(len(key), -1, -1):
        if key[:n] in lines:
            return lines[key[:n]]
    return None


def _validate(data: Any, where: str, lines: dict, origin: dict | None = None) -> Protocol:
    """Validate ``data``; faults name ``where``, the line of the key, and the key path.
    ``origin`` maps key paths that came from ``--set`` to the override text."""
    origin = origin or {}
    if not isinstance(data, dict):
        raise ReproError(f"expected a mapping of protocol keys, got {type(data).__name__}",
                         f"{where}:1" if lines else where)

    def place(path: tuple[str, ...]) -> str:
        # An override is to blame when it set this key, a key above it, or a key below it.
        for key, text in reversed(origin.items()):
            if len(key) == 4 and key[0] == "conditions" and key[3] in ("learn", "observe"):
                key = key[:3]  # a phase `{learn: N}` is validated as kind and episodes
            n = min(len(key), len(path))
            if n and key[:n] == path[:n]:
                return text
        line = _located(lines, path)
        return f"{where}:{line}" if line else where

    try:
        return Protocol.model_validate(data)
    except ValidationError as exc:
        faults = [_fault(err, data, place) for err in exc.errors()[:MAX_FAULTS]]
        faults.sort(key=_line_of)  # top to bottom of the file; --set faults first
        raise (ReproErrors(faults) if len(faults) > 1 else faults[0]) from None
    except _KeyError as exc:
        loc = tuple(exc.key.split("."))
        raise ReproError(exc.message, place(loc), exc.key) from None
    except ReproError as exc:  # from the world: an unknown or meaningless world parameter
        loc = ("world", "params", *(exc.key.split(".") if exc.key else ()))
        message = exc.message
        if message.startswith("unknown parameter(s)"):
            message += _world_param_hint(data)
        raise ReproError(message, place(loc), ".".join(loc)) from None


MAX_FAULTS = 20  # one pass lists this many faults at most


def _fault(err: dict, data: dict, place) -> ReproError:
    """One pydantic error as ``FILE:LINE: key.path: what is wrong``, with the closest known
    key or value when the fault is a misspelling."""
    loc = tuple(str(p) for p in err["loc"] if not str(p).startswith("function-"))
    loc = tuple(p for p in loc if p not in ("int", "dict[str,int]", "literal['all']"))
    msg = err["msg"]
    if len(loc) == 4 and loc[0] == "conditions" and loc[3] == "episodes":
        # the user wrote the phase as `{learn: N}` or `{observe: N}`: name that key
        with contextlib.suppress(LookupError, TypeError, ValueError, AttributeError):
            phase = data["conditions"][loc[1]][int(loc[2])]
            kinds = [k for k in phase if k in ("learn", "observe")] if isinstance(
                phase, Mapping) else []
            if len(kinds) == 1:
                loc = (*loc[:3], str(kinds[0]))
    inner = err.get("ctx", {}).get("error")
    if isinstance(inner, _KeyError):
        loc, msg = tuple(inner.key.split(".")), inner.message
    elif err["type"] == "extra_forbidden":
        msg = "unknown key" + _did_you_mean(loc[-1], _known_keys(loc[:-1]))
    elif err["type"] == "missing":
        msg = "required key is missing"
    elif "input" in err and err["type"] != "value_error":
        msg = f"{msg} (got {_short(err['input'])})"
    msg = msg.removeprefix("Value error, ")
    known = re.search(r"unknown [\w ]+? '([^']*)'.*?\(known: ([^)]*)\)", msg)
    if known:
        msg += _did_you_mean(known.group(1), known.group(2).split(", "))
    return ReproError(msg, place(loc), ".".join(loc) or None)


def _line_of(fault: ReproError) -> int:
    found = re.search(r":(\d+)$", fault.where or "")
    return int(found.group(1)) if found else 0


def _did_you_mean(typed: str, known: Sequence[str]) -> str:
    import difflib

    close = difflib.get_close_matches(typed, list(known), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _known_keys(path: tuple[str, ...]) -> list[str]:
    """The keys the protocol allows at ``path`` (a mapping of the schema), else none."""
    import typing

    model: Any = Protocol
    for part in path:
        field = model.model_fields.get(part)
        inner = [a for a in (field.annotation, *typing.get_args(field.annotation))
                 if isinstance(a, type) and issubclass(a, BaseModel)] if field else []
        if not inner:
            return []
        model = inner[0]
    return list(model.model_fields)


def _world_param_hint(data: dict) -> str:
    """``did you mean`` for the unknown world parameters of ``data`` that are near a known one."""
    import dataclasses
    import difflib

    from repro.worlds import world_class

    with contextlib.suppress(LookupError, TypeError, AttributeError, ReproError):
        fields = [f.name for f in dataclasses.fields(world_class(data["world"]["name"]).Params)]
        hints = []
        for key in data["world"].get("params", {}):
            close = difflib.get_close_matches(key, fields, n=1, cutoff=0.6)
            if key not in fields and close:
                hints.append(f"{close[0]!r} for {key!r}")
        return f"; did you mean {', '.join(hints)}?" if hints else ""
    return ""


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def read_text(path: str | os.PathLike) -> str:
    """The protocol file's text; ``ReproError`` if missing, huge, binary or not UTF-8."""
    name = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ReproError(f"cannot read protocol ({exc.strerror})", name) from None
    if len(raw) > MAX_BYTES:
        raise ReproError(f"file is larger than {MAX_BYTES // 1024} KiB; not a protocol", name)
    if b"\0" in raw:
        raise ReproError("binary file (contains NUL bytes); expected YAML text", name)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ReproError("not UTF-8 text", f"{name}:{line}") from None


def parse_override(text: str) -> tuple[tuple[str, ...], Any]:
    """``key.path=value`` -> (key path, value parsed as a YAML scalar or flow collection)."""
    where = f"--set {text}"
    if "=" not in text:
        raise ReproError("expected key.path=value", where)
    key, _, raw = text.partition("=")
    path = tuple(key.strip().split("."))
    if not all(p and (p.replace("_", "").replace("-", "").isalnum()) for p in path):
        raise ReproError(f"bad key path {key!r}", where)
    if len(raw) > 10000:
        raise ReproError("value too long", where)
    if not raw.strip():
        return path, None  # `key=` sets the key to null (its default, where it has one)
    data, _ = _parse_yaml(raw, where)
    return path, data


def apply_overrides(data: dict, overrides: Sequence[str]) -> tuple[dict, dict]:
    """Apply ``--set`` overrides to raw protocol data; returns (data, origin of each key)."""
    data = copy.deepcopy(data) if data else {}
    origin = {}
    for text in overrides:
        path, value = parse_override(text)
        node = data
        for i, p in enumerate(path[:-1]):
            if isinstance(node, list) and p.isdigit() and int(p) < len(node):
                node = node[int(p)]
                continue
            if not isinstance(node, dict):
                raise ReproError(f"{'.'.join(path[:i])} is not a mapping", f"--set {text}")
            node = node.setdefault(p, {})
        last = path[-1]
        if isinstance(node, list) and last.isdigit() and int(last) < len(node):
            node[int(last)] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ReproError(f"{'.'.join(path[:-1])} is not a mapping", f"--set {text}")
        origin[path] = f"--set {text}"
    return data, origin


def load_protocol(path: str | os.PathLike, overrides: Sequence[str] = ()) -> Protocol:
    """Read, parse and validate a protocol file, then apply ``--set`` overrides.

    Raises ``ReproError`` with ``FILE:LINE: key.path: what is wrong`` for every fault."""
    where = str(path)
    text = read_text(path)
    data, lines = _parse_yaml(text, where)
    if not isinstance(data, dict):
        raise ReproError(f"expected a mapping of protocol keys, got {type(data).__name__}",
                         f"{where}:1")
    if "name" not in data:
        data = {"name": Path(path).stem, **data}
    try:
        json.dumps(data, allow_nan=True)
    except (TypeError, ValueError):
        bad = _first_non_plain(data)
        raise ReproError("values must be plain numbers, strings, lists or mappings",
                         f"{where}:{_located(lines, bad) or 1}", ".".join(bad) or None) from None
    data, origin = apply_overrides(data, overrides)
    proto = _validate(data, where, lines, origin)
    # A path typed on the command line is the user's, relative to where they are; one in the
    # file is relative to the file.
    key = ("observation", "demonstrations")
    base = Path(".") if key in origin else Path(path).parent
    return attach_demonstrations(proto, base, _origin_place(origin, lines, where, key))


def _origin_place(origin: dict, lines: dict, where: str, key: tuple[str, ...]) -> str:
    if key in origin:
        return origin[key]
    line = _located(lines, key)
    return f"{where}:{line}" if line else where


def attach_demonstrations(proto: Protocol, base: Path, place: str = "<protocol>") -> Protocol:
    """Read and validate ``observation.demonstrations`` (relative to ``base`` unless absolute),
    record its content hash, and keep the demonstrations in the protocol for the trials. A
    hash already in the protocol that the file no longer matches is refused: the file
    changed."""
    from repro.worlds import make_world
    from repro.worlds.demofile import read as read_demos

    obs = proto.observation
    if obs.demonstrations is None:
        if obs.demonstrations_sha256 is not None:
            raise ReproError("demonstrations_sha256 without observation.demonstrations", place,
                             "observation.demonstrations_sha256")
        return proto
    file = Path(obs.demonstrations)
    file = file if file.is_absolute() else (base / file)
    try:
        raw = file.read_bytes()
    except OSError as exc:
        raise ReproError(f"cannot read demonstration file {str(file)!r} ({exc.strerror})",
                         place, "observation.demonstrations") from None
    digest = hashlib.sha256(raw).hexdigest()
    if obs.demonstrations_sha256 not in (None, digest):
        raise ReproError(f"the demonstration file {str(file)!r} changed since this protocol "
                         "was resolved (its content hash differs)", place,
                         "observation.demonstrations_sha256")
    world = make_world(proto.world.name, proto.world.params)
    demos = read_demos(file, world=world.name, behaviors=[b.name for b in world.behaviors])
    resolved = proto.model_copy(update={"observation": obs.model_copy(update={
        "demonstrations": str(file.resolve()), "demonstrations_sha256": digest})})
    resolved._recorded = tuple(demos)
    return resolved


def _first_non_plain(data: Any, path: tuple[str, ...] = ()) -> tuple[str, ...]:
    if isinstance(data, dict):
        for k, v in data.items():
            if not isinstance(k, str):
                return path
            found = _first_non_plain(v, (*path, k))
            if found is not None:
                return found
        return None
    if isinstance(data, list):
        for i, v in enumerate(data):
            found = _first_non_plain(v, (*path, str(i)))
            if found is not None:
                return found
        return None
    if data is None or isinstance(data, (bool, int, float, str)):
        return None
    return path


def protocol_from_data(data: Mapping[str, Any], where: str = "<protocol>") -> Protocol:
    """Validate protocol data already in memory (tests, the Python API); a demonstration
    file path is taken relative to the working directory."""
    return attach_demonstrations(_validate(dict(data), where, {}), Path("."), where)


def world_from_overrides(name: str, overrides: Sequence[str] = ()) -> Any:
    """World ``name`` with ``KEY=VALUE`` overrides of its parameters (``repro demonstrate
    --set``), each read and checked as ``--set world.params.KEY=VALUE`` is for a protocol: a
    fault names the override to blame (the one that set the faulty parameter, else the last
    one given) and the key ``world.params.KEY``."""
    from repro.worlds import make_world

    params, origin = apply_overrides({}, overrides)
    try:
        return make_world(name, params)
    except ReproError as exc:
        named = origin.get(tuple(exc.key.split("."))) if exc.key else None
        where = named or (f"--set {overrides[-1]}" if overrides else None)
        key = "world.params" + (f".{exc.key}" if exc.key else "")
        raise ReproError(exc.message, where, key) from None
