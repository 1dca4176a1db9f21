"""The worlds' pymunk fast paths, in one place, with one off switch.

Each reaches under pymunk's public API for speed, and each is checked on a probe before use:

- ``stepper(space)``: a function ``step(dt)`` that calls Chipmunk's ``cpSpaceStep`` directly
  instead of ``Space.step`` (whose Python bookkeeping costs more than the call in a scene of a
  few bodies). Same C call, same arguments: trajectories are bit-identical.
- ``velocity_setter(body)``, ``angle_setter(body)``: functions that set a (kinematic control)
  body's velocity or angle with the C setter pymunk's property calls, without the property and
  attribute-hook layers around it. Same C call, same doubles.
- ``angle_view(body)``: the same for the body's angle (``cpBody.a``), read every control period
  to keep a commanded heading near the body's.
- ``compiled_calls(space, control)``: Chipmunk's step and a control body's setters as plain
  C calls for the compiled soccer period (``repro/worlds/_chipmunk_calls.pyx``, looked up by
  name and type-checked), available only where that module is built and every fast path
  above is on and passed its probe; ``c_stepper(space)`` steps a space from compiled code
  with them (the bare physics floor benchmarks measure).
- ``static_shapes(space, polygons, segments, elasticity, friction)``: fixed wall shapes made
  with Chipmunk's own constructors instead of pymunk's Python ones (which cost about 50 us a
  shape, a third of building a soccer episode): the same C calls in the same order, minus
  pymunk's bookkeeping, which nothing reads for a wall. Freed as pymunk frees its shapes.
- ``position_view(body)``: a live memoryview of the body's two position doubles (Chipmunk's
  ``cpBody.p``, read in place at a fixed byte offset), several times cheaper than
  ``Body.position`` inside a substep loop; a reader of ``Body.position`` with the same interface
  when the path is off or its probe failed. The doubles are the same: readings are identical.

Off switch: the environment variable ``REPRO_FAST=0`` (read when this module is imported, so it
reaches worker processes too), or ``set_enabled(False)`` in this process; either way every
world falls back to pymunk's public API for rollouts built afterwards. A fast path whose probe
fails (another pymunk's internals) warns once on stderr and is not used.
"""

from __future__ import annotations

import functools
import os
import warnings
from collections.abc import Callable

import pymunk

_enabled = os.environ.get("REPRO_FAST", "1").strip() not in ("0", "off", "false", "no")
_probes: dict[str, bool] = {}  # fast path name -> its probe passed (run once, on first use)

# Bytes from the start of a cpBody to its position cpVect: two function pointers (velocity and
# position integration), then the doubles m, m_inv, i, i_inv, cog.x, cog.y. Verified by the probe.
_POSITION_OFFSET = 64
# ... then the cpVects p, v and f, then the angle a. Verified by its own probe.
_ANGLE_OFFSET = _POSITION_OFFSET + 48


def enabled() -> bool:
    """Whether the fast paths are switched on (they are still used only where their probe
    passed)."""
    return _enabled


def set_enabled(flag: bool) -> None:
    """Switch the fast paths on or off for rollouts built from now on in this process."""
    global _enabled
    _enabled = bool(flag)


def _warn_once(name: str, why: str) -> None:
    warnings.warn(
        f"repro: pymunk fast path '{name}' is not used: its probe failed ({why}); "
        "falling back to pymunk's public API (same results, slower)",
        RuntimeWarning,
        stacklevel=3,
    )


def probe(name: str, check: Callable[[], None]) -> bool:
    """Run ``check`` once per process for fast path ``name``; any exception means it failed
    (warned once on stderr). Worlds use it for fast paths of their own."""
    if name not in _probes:
        # Not passed while it runs: a check that builds what uses this path (an episode,
        # say) gets the plain path for it instead of running the check again within itself.
        _probes[name] = False
        try:
            check()
            _probes[name] = True
        except Exception as exc:  # noqa: BLE001 - any failure means: do not use it
            _probes[name] = False
            _warn_once(name, f"{type(exc).__name__}: {exc}")
    return _probes[name]


# ---- Chipmunk's step, called directly -------------------------------------------------------

def _raw_step_parts(space: pymunk.Space):
    from pymunk._chipmunk import ffi, lib

    pending = (space._bodies_to_check, space._add_later, space._remove_later,
               space._post_step_callbacks, space._removed_shapes)
    # A non-owning copy of the pointer: pymunk's own handle frees the C space when its last
    # reference goes, and a stepper holding it could outlive the Space object, whose bodies
    # are freed with it: the C space would then be freed after its bodies (a crash in
    # pymunk's spacefree). The episode that uses a stepper holds the Space.
    return lib.cpSpaceStep, ffi.cast(ffi.typeof(space._space), space._space), pending


def _probe_step() -> None:
    # Two identical scenes (a sliding disc hits a wall), one stepped each way: same doubles.
    def scene():
        space = pymunk.Space()
        body = pymunk.Body(1.0, 1.0)
        body.position, body.velocity = (0.0, 0.0), (3.0, 0.5)
        wall = pymunk.Segment(space.static_body, (1.0, -5.0), (1.0, 5.0), 0.1)
        space.add(body, pymunk.Circle(body, 0.2), wall)
        return space, body

    (s1, b1), (s2, b2) = scene(), scene()
    raw, handle, _ = _raw_step_parts(s2)
    s2.step(0.01)  # the first step adds the bodies through the public path, as in a world
    s1.step(0.01)
    for _ in range(60):
        s1.step(0.01)
        raw(handle, 0.01)
    if tuple(b1.position) != tuple(b2.position) or tuple(b1.velocity) != tuple(b2.velocity):
        raise AssertionError("direct cpSpaceStep differs from Space.step")


def stepper(space: pymunk.Space) -> Callable[[float], None]:
    """A function ``step(dt)`` equivalent to ``space.step(dt)`` (seconds) for spaces with no
    callbacks that never change inside a step: Chipmunk's step called directly while nothing
    is pending, the public method whenever anything is (e.g. a body added since the last step).
    ``space.step`` itself when the fast paths are off or the probe failed."""
    if not (_enabled and probe("direct step", _probe_step)):
        return space.step
    try:
        raw, handle, pending = _raw_step_parts(space)
    except (ImportError, AttributeError):  # pragma: no cover - probe passed on another space
        return space.step
    public = space.step
    b, a, r, c, s = pending

    def step(dt: float) -> None:
        if b or a or r or c or s:
            public(dt)
        else:
            raw(handle, dt)

    return step


def settled_stepper(space: pymunk.Space) -> Callable[[float], None]:
    """``step(dt)`` calling Chipmunk's step with no check at all, for a space that has been
    stepped once through ``space.step`` or ``stepper`` and has had nothing added or removed
    since (pymunk's pending lists are then empty and stay so without callbacks). ``space.step``
    itself when the fast paths are off or the probe failed."""
    if not (_enabled and probe("direct step", _probe_step)):
        return space.step
    raw, handle, _ = _raw_step_parts(space)
    return functools.partial(raw, handle)


# ---- body velocity and angle set through the C setters ----------------------------------------

def _probe_setters() -> None:
    from pymunk._chipmunk import lib

    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    functools.partial(lib.cpBodySetVelocity, body._body)((0.75, -1.5))
    functools.partial(lib.cpBodySetAngle, body._body)(2.5)
    functools.partial(lib.cpBodySetPosition, body._body)((-3.25, 0.125))
    if (tuple(body.velocity) != (0.75, -1.5) or body.angle != 2.5
            or tuple(body.position) != (-3.25, 0.125)):
        raise AssertionError("cpBodySetVelocity / cpBodySetAngle / cpBodySetPosition did not "
                             "set the body")


def velocity_setter(body: pymunk.Body) -> Callable[[tuple[float, float]], None]:
    """A function ``set((vx, vy))`` (m/s) doing what ``body.velocity = (vx, vy)`` does (keep
    ``body`` alive while it is used)."""
    if not (_enabled and probe("C setters", _probe_setters)):
        return functools.partial(setattr, body, "velocity")
    from pymunk._chipmunk import lib

    return functools.partial(lib.cpBodySetVelocity, body._body)


def angle_setter(body: pymunk.Body) -> Callable[[float], None]:
    """A function ``set(angle)`` (rad) doing what ``body.angle = angle`` does."""
    if not (_enabled and probe("C setters", _probe_setters)):
        return functools.partial(setattr, body, "angle")
    from pymunk._chipmunk import lib

    return functools.partial(lib.cpBodySetAngle, body._body)


# ---- body positions read in place -----------------------------------------------------------

def _view(body: pymunk.Body, offset: int, doubles: int) -> memoryview:
    from pymunk._chipmunk_cffi import ffi

    raw = ffi.buffer(ffi.cast("char *", body._body) + offset, 8 * doubles)
    return memoryview(raw).cast("d")


def _probe_reading(offset: int, attr: str, start, rate: str, speed) -> None:
    """A body whose ``attr`` is set to ``start`` and changes at ``speed`` (attribute
    ``rate``): the doubles at ``offset`` must read ``attr`` and follow it over one step."""
    space = pymunk.Space()
    probe = pymunk.Body(1.0, 1.0)
    setattr(probe, attr, start)
    setattr(probe, rate, speed)
    space.add(probe)
    doubles = 2 if isinstance(start, tuple) else 1
    v = _view(probe, offset, doubles)

    def now() -> tuple:
        value = getattr(probe, attr)
        return tuple(value) if doubles == 2 else (value,)

    if tuple(v) != now():
        raise AssertionError(f"bytes at offset {offset} are not the body's {attr}")
    space.step(0.1)
    if tuple(v) != now() or now() == (start if doubles == 2 else (start,)):
        raise AssertionError(f"the {attr} view does not follow the body")


def _probe_view() -> None:
    _probe_reading(_POSITION_OFFSET, "position", (1.234567, -7.654321), "velocity", (0.5, 0.25))


class _PublicReading:
    """A live reading of ``body.position`` through pymunk's public API, used where the view is
    off: unpacks, indexes and converts to an array like the memoryview does."""

    __slots__ = ("body", "name")

    def __init__(self, body: pymunk.Body, name: str):
        self.body, self.name = body, name

    def __iter__(self):
        return iter(tuple(getattr(self.body, self.name)))

    def __len__(self) -> int:
        return 2

    def __getitem__(self, i):
        return tuple(getattr(self.body, self.name))[i]


def position_view(body: pymunk.Body):
    """A live reading of ``body``'s position: two doubles ``(x, y)`` in metres that change as
    the space steps (unpack it, index it or pass it to ``np.array``; keep ``body`` alive while
    it is used). A memoryview of Chipmunk's struct when the fast path is on and its probe
    passed, else a reader of ``Body.position``: the same doubles either way."""
    if not (_enabled and probe("position view", _probe_view)):
        return _PublicReading(body, "position")
    return _view(body, _POSITION_OFFSET, 2)


def _probe_angle() -> None:
    _probe_reading(_ANGLE_OFFSET, "angle", 0.123456, "angular_velocity", -2.5)


def angle_view(body: pymunk.Body):
    """A live reading of ``body``'s angle (rad) as ``view[0]``: a memoryview of Chipmunk's
    struct when the fast path is on and its probe passed, else a reader of ``Body.angle``;
    the same double either way (keep ``body`` alive while it is used)."""
    if not (_enabled and probe("angle view", _probe_angle)):
        return _PublicAngle(body)
    return _view(body, _ANGLE_OFFSET, 1)


class _PublicAngle:
    """``Body.angle`` read as ``reading[0]``, where the angle view is off."""

    __slots__ = ("body",)

    def __init__(self, body: pymunk.Body):
        self.body = body

    def __getitem__(self, i):
        return (self.body.angle,)[i]


def is_fast(view) -> bool:
    """Whether ``view`` (from ``position_view``) reads the struct in place."""
    return isinstance(view, memoryview)


# ---- Chipmunk's calls for compiled code ------------------------------------------------------

def _calls_module():
    try:
        from repro.worlds import _chipmunk_calls
    except ImportError:  # not built (no Cython or no compiler): the cffi calls alone
        return None
    return _chipmunk_calls


def _probe_compiled_calls() -> None:
    # Two identical scenes as in _probe_step, one stepped by cffi's cpSpaceStep and one by
    # the compiled call, each driven through a kinematic control body by a pivot joint
    # (velocity and angle set each way): the same doubles at every step.
    calls = _calls_module()

    def scene():
        space = pymunk.Space()
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        body = pymunk.Body(1.0, 1.0)
        body.position = (0.0, 0.0)
        wall = pymunk.Segment(space.static_body, (1.0, -5.0), (1.0, 5.0), 0.1)
        pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
        pivot.max_bias, pivot.max_force = 0.0, 50.0
        gear = pymunk.GearJoint(control, body, 0.0, 1.0)
        gear.max_bias, gear.max_force = 3.0, 20.0
        space.add(body, control, pymunk.Circle(body, 0.2), wall, pivot, gear)
        space.step(0.01)
        return space, body, control

    (s1, b1, c1), (s2, b2, c2) = scene(), scene()
    step1, set_v, set_a = settled_stepper(s1), velocity_setter(c1), angle_setter(c1)
    step2, drive2 = calls.SpaceStep(s2), calls.ControlDrive(c2)
    for i in range(60):
        vx, vy, angle = 3.0 - 0.1 * i, 0.5 + 0.05 * i, 0.3 * i
        set_v((vx, vy))
        set_a(angle)
        drive2.command(vx, vy, angle)
        step1(0.01)
        step2.step(0.01)
        if ((*b1.position, *b1.velocity, b1.angle, *c1.velocity, c1.angle)
                != (*b2.position, *b2.velocity, b2.angle, *c2.velocity, c2.angle)):
            raise AssertionError("the compiled Chipmunk calls move a body differently")
    drive2.command(0.0, 0.0)  # no angle: the angle is kept
    if tuple(c2.velocity) != (0.0, 0.0) or c2.angle != angle:
        raise AssertionError("ControlDrive.command(0, 0) did not hold the angle")


def compiled_calls(space: pymunk.Space, control: pymunk.Body):
    """``(step, drive)`` for compiled code: ``step.step(dt)`` steps ``space`` (stepped once
    before, nothing pending, as for ``settled_stepper``) and ``drive.command(vx, vy,
    angle=None)`` sets the kinematic ``control`` body as ``geometry.Drive.command`` does,
    both plain C calls to Chipmunk's functions, looked up by name
    (``repro/worlds/_chipmunk_calls.pyx``). None where that module is not built, the fast
    paths are off or its probe failed."""
    calls = _calls_module()
    if calls is None or not (_enabled and probe("direct step", _probe_step)
                             and probe("C setters", _probe_setters)
                             and probe("compiled Chipmunk calls", _probe_compiled_calls)):
        return None
    return calls.SpaceStep(space), calls.ControlDrive(control)


def c_stepper(space: pymunk.Space) -> Callable[[float, int], None] | None:
    """``run(dt, n)``: ``n`` substeps of ``dt`` seconds of ``space`` (stepped once before),
    called from compiled code with no Python between them: the floor of the bare physics that
    a benchmark compares a period against. None where the compiled calls are not available."""
    calls = compiled_calls(space, space.static_body)
    return None if calls is None else calls[0].steps


# ---- static walls made with Chipmunk's own constructors -------------------------------------

@functools.cache
def _shape_calls():
    from pymunk._chipmunk import ffi, lib

    null, get_space, remove, free = ffi.NULL, lib.cpShapeGetSpace, lib.cpSpaceRemoveShape, \
        lib.cpShapeFree

    def free_shape(cp_shape) -> None:
        # pymunk's own shape finaliser: out of its space if still in one, then freed. Either
        # order of death is safe: a space freed first has removed every shape it held.
        cp_space = get_space(cp_shape)
        if cp_space != null:
            remove(cp_space, cp_shape)
        free(cp_shape)

    return ffi, lib, free_shape


def _raw_static_shapes(space, polygons, segments, elasticity, friction) -> list:
    ffi, lib, free_shape = _shape_calls()
    body = space.static_body._body
    identity = (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)  # pymunk's Transform.identity()
    made = []
    for vertices in polygons:
        made.append(lib.cpPolyShapeNew(body, len(vertices), vertices, identity, 0.0))
    for a, b, radius in segments:
        made.append(lib.cpSegmentShapeNew(body, a, b, radius))
    shapes = []
    for cp_shape in made:
        shape = ffi.gc(cp_shape, free_shape)
        lib.cpShapeSetElasticity(shape, elasticity)
        lib.cpShapeSetFriction(shape, friction)
        lib.cpSpaceAddShape(space._space, shape)
        shapes.append(shape)
    return shapes


def _probe_static_shapes() -> None:
    # A disc thrown at a box and a segment wall: pymunk's shapes against the raw ones, the
    # same doubles at every step; then both orders of freeing a space and its raw shapes.
    box = [(1.0, -1.0), (1.5, -1.0), (1.5, 1.0), (1.0, 1.0)]
    wall = ((-1.0, -2.0), (-1.0, 2.0), 0.05)

    def scene(raw: bool):
        space = pymunk.Space()
        keep = None
        if raw:
            keep = _raw_static_shapes(space, [box], [wall], 0.5, 0.3)
        else:
            for shape in (pymunk.Poly(space.static_body, box, radius=0.0),
                          pymunk.Segment(space.static_body, *wall)):
                shape.elasticity, shape.friction = 0.5, 0.3
                space.add(shape)
        body = pymunk.Body(1.0, 0.5)
        body.position, body.velocity, body.angular_velocity = (0.0, 0.1), (4.0, 0.7), 1.0
        disc = pymunk.Circle(body, 0.2)
        disc.elasticity, disc.friction = 1.0, 0.3
        space.add(body, disc)
        return space, body, keep

    (s1, b1, _), (s2, b2, keep) = scene(False), scene(True)
    turns, moving_right = 0, True
    for _ in range(150):
        s1.step(0.01)
        s2.step(0.01)
        if (tuple(b1.position) != tuple(b2.position) or tuple(b1.velocity) != tuple(b2.velocity)
                or b1.angle != b2.angle):
            raise AssertionError("walls made in C move a body differently")
        if (b1.velocity.x > 0.0) != moving_right:
            turns, moving_right = turns + 1, not moving_right
    if turns < 2:
        raise AssertionError("the probe's disc did not bounce off both walls")
    del s2, b2  # the space before its shapes
    del keep
    s3, _, keep3 = scene(True)
    del keep3  # the shapes before their space
    s3.step(0.01)


def static_shapes(space: pymunk.Space, polygons, segments, elasticity: float,
                  friction: float) -> list | None:
    """Add fixed walls to ``space`` on its static body: convex ``polygons`` (vertex lists,
    metres, radius 0, as ``pymunk.Poly(space.static_body, vertices)``) and then ``segments``
    (``(a, b, radius)``, as ``pymunk.Segment``), each with ``elasticity`` and ``friction``,
    added in that order (Chipmunk numbers shapes as they are added, and its contact order
    follows). Made with Chipmunk's constructors, not pymunk's: returns the shapes, which the
    caller keeps as long as the space (pymunk's ``space.shapes`` does not list them). None
    where the fast paths are off or the probe failed: the caller builds them with pymunk."""
    if not (_enabled and probe("static shapes", _probe_static_shapes)):
        return None
    return _raw_static_shapes(space, polygons, segments, elasticity, friction)
