"""The soccer world's parameters (``SoccerParams``, ``SoccerWorld.Params``): every quantity of
the field, the robots and the ball with its default, unit and range, and the cross-checks a
physicist would make."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from repro.errors import ReproError
from repro.worlds.params import check_fields

BALL_ACTIONS = ("push", "position")  # the two readings of the paper's ball actions


@dataclass(frozen=True)
class SoccerParams:
    """Parameters of the soccer world (metres, seconds, kilograms, radians)."""

    field_length: float = 6.0  # x extent of the walled field
    field_width: float = 4.0  # y extent of the walled field
    goal_low: float = 1.3  # lower post of the goal mouth in the right wall (y)
    goal_high: float = 2.7  # upper post of the goal mouth (y)
    goal_depth: float = 0.4  # depth of the goal box behind the right wall (x)
    goal_point: tuple[float, float] = (6.0, 2.0)  # the goal for distances and angles
    shoot_target: tuple[float, float] = (6.25, 2.0)  # where ball_to_goal pushes the ball
    wall_thickness: float = 0.5  # walls are solid blocks this thick (no tunnelling)
    elasticity: float = 0.5  # of every shape; pymunk multiplies the two shapes' values
    surface_friction: float = 0.3  # Coulomb friction of every shape against another
    ball_radius: float = 0.11
    ball_mass: float = 0.45
    ball_mu: float = 0.05  # rolling friction: force cap mu * m * g to the floor
    robot_radius: float = 0.25
    robot_mass: float = 20.0
    robot_speed: float = 1.0  # top speed of the omni-directional drive, m/s
    robot_force: float = 400.0  # drive force cap, N
    idle_force: float = 2000.0  # brake force cap of the robot standing still, N
    robot_torque: float = 200.0  # heading torque cap, N m
    robot_turn_rate: float = 6.0  # heading turn rate cap, rad/s
    collision_slop: float = 0.005  # allowed overlap of shapes, m
    solver_iterations: int = 10  # pymunk solver passes per step
    physics_dt: float = 1.0 / 30.0  # longest physics step, s (a period is whole substeps)
    control_period: float = 0.2  # one action decision / observation step, s
    episode_steps: int = 100  # default episode length, control periods
    bins: int = 11  # default bins of every state variable
    distance_max: float = 7.2  # range of d_b, d_g, d_r is [0, distance_max] (field diagonal)
    ball_gap: float = 0.05  # approach_ball: robot-ball surface gap at most this
    goal_radius: float = 0.7  # approach_goal: robot centre within this of goal_point
    teammate_gap: float = 0.1  # approach_teammate: robot-robot surface gap at most this
    pass_gap: float = 0.05  # pass: ball-teammate surface gap at most this
    cell_x: tuple[float, ...] = (1.0, 3.0, 5.0)  # evaluation cell centres (x)
    cell_y: tuple[float, ...] = (2.0 / 3.0, 2.0, 10.0 / 3.0)  # evaluation cell centres (y)
    jitter: float = 0.3  # random starts: uniform offset of each cell centre, up to this
    observation_sigma: float = 0.05  # observer's Gaussian position noise, m
    push_tolerance: float = 0.2  # push only within this angle of the line behind the ball
    approach_gap: float = 0.04  # gap to the ball kept at the staging point behind it
    orbit_gap: float = 0.15  # extra clearance when circling around the ball
    lateral_gain: float = 3.0  # sideways correction while pushing, (m/s) per m off the line
    wall_margin: float = 0.02  # staging points are kept this far from the walls
    avoid_gap: float = 0.15  # gap kept to the standing robot when driving past it
    avoid_range: float = 1.2  # the standing robot is avoided when closer than this, m
    # what ball_to_goal / ball_to_teammate do: "push" the ball all the way to the target, or
    # "position": take up the staging point behind the ball and hold it (the paper's "going in
    # front of the ball while watching the goal / the teammate")
    ball_actions: str = "position"

    def __post_init__(self):
        check_fields(self, points=("goal_point", "shoot_target"), lists=("cell_x", "cell_y"),
                     choices={"ball_actions": BALL_ACTIONS}, integers=_INTEGERS,
                     ranges=_RANGES, may_be_low=_MAY_BE_ZERO)
        _soccer_cross_checks(self)


# Meaningful ranges (metres, seconds, kilograms, radians): the upper ends are far beyond any
# sensible study, so a value past one is a typo (or a run that would never end).
_RANGES = {
    "field_length": 100.0, "field_width": 100.0, "goal_low": 100.0, "goal_high": 100.0,
    "goal_depth": 10.0, "wall_thickness": 10.0, "elasticity": 1.0, "surface_friction": 10.0,
    "ball_radius": 5.0, "ball_mass": 1e3, "ball_mu": 10.0, "robot_radius": 5.0,
    "robot_mass": 1e4, "robot_speed": 20.0, "robot_force": 1e6, "idle_force": 1e6,
    "robot_torque": 1e6, "robot_turn_rate": 100.0, "collision_slop": 1.0,
    "physics_dt": 1.0 / 30.0, "control_period": 5.0, "distance_max": 1e4, "ball_gap": 10.0,
    "goal_radius": 100.0, "teammate_gap": 10.0, "pass_gap": 10.0, "jitter": 10.0,
    "observation_sigma": 1.0, "push_tolerance": math.pi, "approach_gap": 1.0,
    "orbit_gap": 1.0, "lateral_gain": 100.0, "wall_margin": 1.0, "avoid_gap": 1.0,
    "avoid_range": 100.0,
}
_RANGES = {k: (0.0, v) for k, v in _RANGES.items()}
_INTEGERS = {"solver_iterations": (1, 1000), "episode_steps": (1, 100000), "bins": (1, 1000)}
MAX_SUBSTEPS = 200  # physics steps per control period; more only burns time


def _soccer_cross_checks(p: SoccerParams) -> None:
    """What a physicist would check: the goal fits the field and the ball fits the goal, the
    physics step is fine enough but not absurdly fine, and every evaluation cell holds a robot
    inside the walls, apart from the others, and not already at any behavior's goal."""
    L, W = p.field_length, p.field_width
    if not 0 < p.goal_low < p.goal_high < W:
        raise ReproError("need 0 < goal_low < goal_high < field_width", key="goal_low")
    if 2 * p.ball_radius >= p.goal_high - p.goal_low:
        raise ReproError("the ball (2 * ball_radius) does not fit through the goal mouth",
                         key="ball_radius")
    if 2 * p.ball_radius > p.goal_depth:
        raise ReproError("the goal box is shallower than the ball (2 * ball_radius)",
                         key="goal_depth")
    if p.ball_radius > p.robot_radius:
        raise ReproError("a ball larger than the robots cannot be pushed as modelled",
                         key="ball_radius")
    if 2 * p.robot_radius + 2 * p.wall_margin >= min(L, W) / 2:
        raise ReproError("the robots are too large for the field", key="robot_radius")
    if p.collision_slop >= p.ball_radius / 2:
        raise ReproError("must be well below ball_radius (shapes would sink into each other)",
                         key="collision_slop")
    for name in ("goal_point", "shoot_target"):
        x, y = getattr(p, name)
        if not (0 <= x <= L + p.goal_depth and 0 <= y <= W):
            raise ReproError(f"{[x, y]} lies outside the field and goal box", key=name)
    if p.physics_dt > p.control_period:
        raise ReproError("must not exceed control_period", key="physics_dt")
    substeps = math.ceil(p.control_period / p.physics_dt - 1e-9)
    if substeps > MAX_SUBSTEPS:
        raise ReproError(f"control_period / physics_dt = {substeps} physics steps per period "
                         f"(at most {MAX_SUBSTEPS})", key="physics_dt")
    margin = p.robot_radius + p.jitter
    for name, values, size in (("cell_x", p.cell_x, L), ("cell_y", p.cell_y, W)):
        for i, c in enumerate(values):
            if not margin <= c <= size - margin:
                raise ReproError(f"cell {c:g} is outside [{margin:g}, {size - margin:g}] (a robot "
                                 "of robot_radius, jittered by jitter, must stay inside the "
                                 "walls)", key=f"{name}.{i}")
    cells = [(x, y) for x in p.cell_x for y in p.cell_y]
    if len(cells) < 3:
        raise ReproError("need at least 3 evaluation cells (len(cell_x) * len(cell_y))",
                         key="cell_x")
    rr, rb = p.robot_radius, p.ball_radius
    need = max(2 * rr + p.teammate_gap, rr + rb + max(p.ball_gap, p.pass_gap))
    sep = min(math.dist(a, b) for a, b in itertools.combinations(cells, 2))
    if sep - 2 * p.jitter <= need:
        raise ReproError(f"evaluation cells {sep:g} m apart (less 2 * jitter) leave no room "
                         f"between the bodies (need more than {need:g} m): they would overlap "
                         "or start at a behavior's goal", key="cell_x")
    for x, y in cells:
        if math.dist((x, y), p.goal_point) <= p.goal_radius:
            raise ReproError(f"cell ({x:g}, {y:g}) is within goal_radius of goal_point: "
                             "approach_goal would succeed where it starts", key="goal_radius")
    reach = max(math.dist(a, b) for a in [*cells, tuple(p.goal_point)] for b in cells)
    if p.distance_max < reach:
        raise ReproError(f"below the largest starting distance {reach:.3g} m: distances would "
                         "be clipped", key="distance_max")
    if p.distance_max > 10 * math.hypot(L, W):
        raise ReproError("more than ten field diagonals: nearly every distance falls in the "
                         "first bin", key="distance_max")


# parameters that may be 0 (the others must be positive)
_MAY_BE_ZERO = {"elasticity", "surface_friction", "ball_mu", "observation_sigma", "jitter",
                "approach_gap", "orbit_gap", "lateral_gain", "wall_margin", "avoid_gap",
                "avoid_range", "ball_gap", "teammate_gap", "pass_gap", "collision_slop"}
