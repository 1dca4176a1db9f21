"""The protocol file: YAML parsed safely, validated into typed frozen objects (pydantic v2).

Every fault becomes one ``ReproError`` line ``FILE:LINE: key.path: what is wrong``. The loader
refuses what YAML allows but a protocol never needs: aliases (no alias bombs), duplicate keys,
tags that would build Python objects, deep nesting, huge files, text that is not UTF-8.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import json
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import (
    BaseModel,
    ValidationError,
)

from repro.errors import ReproError, ReproErrors
from repro.pipeline.protocol_spec import (  # noqa: F401  (the schema, re-exported)
    AnswerRule,
    DynaQSpec,
    EvaluationSpec,
    ImplicitImitationSpec,
    InversePlanningSpec,
    LearnerKind,
    LearnerSpec,
    ObservationRule,
    ObservationSpec,
    Phase,
    Phases,
    Protocol,
    QLearningSpec,
    Range,
    RecognitionMethod,
    RecognitionSpec,
    Tup,
    ValueReading,
    WorldSpec,
    _KeyError,
)

MAX_BYTES = 1 << 20  # a protocol is a page of settings; anything larger is a mistake
MAX_DEPTH = 12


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
