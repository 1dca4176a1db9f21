"""Small pymunk builders shared by the worlds (top-down 2D, metres, seconds, kilograms).

The pattern is the one of pymunk's ``examples/tank.py``: a dynamic body is driven by a kinematic
*control body* through a pivot joint (matches linear velocity) and a gear joint (matches the
angle), each with a capped force, so the body accelerates physically, pushes other bodies with
at most that force, and is stopped by walls. Top-down floor friction is the same pair of joints
to the space's static body with the cap ``mu * m * g``: it brakes a sliding body at ``mu * g``
and holds a resting one against any smaller push.

API (everything a world needs, nothing more):

- ``new_space(collision_slop)``: an empty gravity-free space.
- ``static_segment(space, a, b, radius, elasticity, friction)``: one thin wall piece.
- ``static_box(space, (x0, y0), (x1, y1), elasticity, friction)``: a solid wall block with
  square corners; make walls thick (several ball radii) so a fast body cannot tunnel through.
- ``dynamic_circle(space, position, radius, mass, elasticity, friction)`` and
  ``dynamic_box(space, position, size, mass, elasticity, friction)``: ``(body, shape)``.
- ``add_drive(space, body, max_force, max_torque, turn_rate)``: a ``Drive``; call
  ``drive.command(vx, vy, angle)`` to set the velocity (m/s) and heading (rad) to follow.
- ``add_floor_friction(space, body, mu)``: the friction joints of a body on the floor.

No collision callbacks are installed: contacts are left to the solver, and worlds read
positions after each step (the cheaper ways to step and read are in ``repro.worlds.fastpath``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pymunk

from repro.worlds import fastpath

GRAVITY = 9.81  # m/s^2, for floor friction caps mu * m * g


def new_space(collision_slop: float, iterations: int = 10) -> pymunk.Space:
    """An empty top-down space: no gravity, no damping, ``collision_slop`` in metres (pymunk's
    default 0.1 is far too large for metre-scale scenes), ``iterations`` solver passes."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.damping = 1.0
    space.collision_slop = collision_slop
    space.iterations = iterations
    return space


def static_segment(
    space: pymunk.Space,
    a: tuple[float, float],
    b: tuple[float, float],
    radius: float,
    elasticity: float,
    friction: float,
) -> pymunk.Segment:
    """A wall piece from ``a`` to ``b`` of half-thickness ``radius`` on the static body. Pass the
    centre line: a wall whose inner face is the line x = 0 has its centre line at x = -radius."""
    seg = pymunk.Segment(space.static_body, a, b, radius)
    seg.elasticity = elasticity
    seg.friction = friction
    space.add(seg)
    return seg


def static_box(
    space: pymunk.Space,
    low: tuple[float, float],
    high: tuple[float, float],
    elasticity: float,
    friction: float,
) -> pymunk.Poly:
    """A solid axis-aligned wall block from corner ``low`` to corner ``high`` on the static
    body (square corners, unlike a segment's round caps)."""
    (x0, y0), (x1, y1) = low, high
    box = pymunk.Poly(space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)], radius=0.0)
    box.elasticity = elasticity
    box.friction = friction
    space.add(box)
    return box


def static_walls(space: pymunk.Space, boxes=(), segments=(), elasticity: float = 0.0,
                 friction: float = 0.0) -> list:
    """Fixed walls on the static body: axis-aligned blocks ``boxes`` (``(low, high)`` corner
    pairs, as ``static_box``), then ``segments`` (``(a, b, radius)``, as ``static_segment``),
    added in that order. Through ``fastpath.static_shapes`` where it is on (the same shapes,
    made faster); returns what must be kept alive with ``space``."""
    polygons = [[(x0, y0), (x1, y0), (x1, y1), (x0, y1)] for (x0, y0), (x1, y1) in boxes]
    made = fastpath.static_shapes(space, polygons, segments, elasticity, friction)
    if made is not None:
        return made
    return ([static_box(space, low, high, elasticity, friction) for low, high in boxes]
            + [static_segment(space, a, b, r, elasticity, friction) for a, b, r in segments])


def _add_dynamic(space, body, shape, position, elasticity, friction):
    body.position = position
    shape.elasticity = elasticity
    shape.friction = friction
    space.add(body, shape)
    return body, shape


def dynamic_circle(
    space: pymunk.Space,
    position: tuple[float, float],
    radius: float,
    mass: float,
    elasticity: float,
    friction: float,
) -> tuple[pymunk.Body, pymunk.Circle]:
    """A solid disc of ``radius`` and ``mass`` at ``position``, added to ``space``."""
    body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0.0, radius))
    shape = pymunk.Circle(body, radius)
    return _add_dynamic(space, body, shape, position, elasticity, friction)


def dynamic_box(
    space: pymunk.Space,
    position: tuple[float, float],
    size: tuple[float, float],
    mass: float,
    elasticity: float,
    friction: float,
) -> tuple[pymunk.Body, pymunk.Poly]:
    """A solid axis-aligned box of ``size`` (width, height) and ``mass`` centred at
    ``position``, added to ``space``."""
    body = pymunk.Body(mass, pymunk.moment_for_box(mass, size))
    shape = pymunk.Poly.create_box(body, size)
    return _add_dynamic(space, body, shape, position, elasticity, friction)


@dataclass
class Drive:
    """The kinematic control body that drives ``body``, and its two joints."""

    body: pymunk.Body  # the driven dynamic body
    control: pymunk.Body  # kinematic; its velocity and angle are the commands
    pivot: pymunk.PivotJoint  # velocity matching, force cap = drive force
    gear: pymunk.GearJoint  # angle matching at a capped turn rate
    # the control body's setters (C calls when the fast path is on; run every control period)
    _set_velocity: object = field(init=False, repr=False, compare=False)
    _set_angle: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        self._set_velocity = fastpath.velocity_setter(self.control)
        self._set_angle = fastpath.angle_setter(self.control)

    def command(self, vx: float, vy: float, angle: float | None = None) -> None:
        """Follow velocity ``(vx, vy)`` (m/s) and, when given, turn toward heading ``angle``
        (rad). ``command(0, 0)`` holds the body still (up to the force cap)."""
        self._set_velocity((vx, vy))
        if angle is not None:
            self._set_angle(angle)


def add_drive(
    space: pymunk.Space,
    body: pymunk.Body,
    max_force: float,
    max_torque: float,
    turn_rate: float,
) -> Drive:
    """Drive ``body`` through a kinematic control body: a pivot joint without position
    correction (``max_bias = 0``: it matches velocities only) capped at ``max_force`` newtons,
    and a gear joint that turns the body toward the control body's angle at up to ``turn_rate``
    rad/s with at most ``max_torque`` N m. The control body starts at rest with the body's
    angle, so a fresh drive holds the body still."""
    control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    control.position = body.position
    control.angle = body.angle
    pivot = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
    pivot.max_bias = 0.0
    pivot.max_force = max_force
    gear = pymunk.GearJoint(control, body, 0.0, 1.0)
    gear.error_bias = 0.0  # correct the whole angle error each step, limited by max_bias
    gear.max_bias = turn_rate
    gear.max_force = max_torque
    space.add(control, pivot, gear)
    return Drive(body=body, control=control, pivot=pivot, gear=gear)


def add_floor_friction(
    space: pymunk.Space, body: pymunk.Body, mu: float, torque_arm: float | None = None
) -> tuple[pymunk.PivotJoint, pymunk.GearJoint]:
    """Top-down floor friction of ``body``: a pivot joint to the static body with force cap
    ``mu * m * g`` (brakes sliding at ``mu * g``) and a gear joint whose torque cap is that force
    times ``torque_arm`` (metres; default the body's radius of gyration), which stops spin."""
    force = mu * body.mass * GRAVITY
    if torque_arm is None:
        torque_arm = (body.moment / body.mass) ** 0.5
    pivot = pymunk.PivotJoint(space.static_body, body, (0.0, 0.0), (0.0, 0.0))
    pivot.max_bias = 0.0
    pivot.max_force = force
    gear = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
    gear.max_bias = 0.0
    gear.max_force = force * torque_arm
    space.add(pivot, gear)
    return pivot, gear
