"""The tabletop world's parameters (``TabletopParams``, ``TabletopWorld.Params``): every
quantity of the table, the palms, the boxes and the areas with its default, unit and range, and
the cross-checks a physicist would make."""

from __future__ import annotations

import math
from dataclasses import dataclass

from repro.errors import ReproError
from repro.worlds.params import check_fields


@dataclass(frozen=True)
class TabletopParams:
    """Parameters of the tabletop world (metres, seconds, kilograms). Defaults: the layout of
    TabletopWorld's docstring."""

    table_width: float = 1.2
    """Table extent along x (the players' left-right), walled at x = 0 and x = table_width."""
    table_depth: float = 0.8
    """Table extent along y (from the learner's edge y = 0 to the other player's edge)."""
    wall_thickness: float = 0.05
    """Half-thickness of the walls along the table edges (thick, so nothing tunnels out)."""
    palm_radius: float = 0.04
    """Radius of a palm (a disc seen from above)."""
    palm_mass: float = 1.0
    """Mass of a palm."""
    palm_speed: float = 0.3
    """Top speed of a palm (m/s)."""
    palm_force: float = 20.0
    """Force cap of a palm's drive (N): its acceleration limit and its pushing force."""
    servo_rate: float = 15.0
    """Gain of a palm's position servo (1/s): it slows down within palm_speed/servo_rate of
    its target."""
    learner_rest: tuple[float, float] = (0.6, 0.04)
    """Where the learner's palm rests at its table edge while the other player acts."""
    other_rest: tuple[float, float] = (0.6, 0.76)
    """Where the other player's palm rests at its table edge while the learner acts."""
    box_size: float = 0.08
    """Side of a (square) box."""
    box_mass: float = 0.5
    """Mass of a box."""
    floor_mu: float = 0.4
    """Box-table friction coefficient (the floor friction cap is floor_mu * box_mass * g)."""
    contact_friction: float = 0.5
    """Coulomb friction of palm, box and wall shapes against each other."""
    elasticity: float = 0.0
    """Restitution of every shape (tabletop objects do not bounce)."""
    red_box: tuple[float, float] = (1.05, 0.65)
    """Nominal centre of the red box (far from the learner, near the other player)."""
    blue_box: tuple[float, float] = (0.5, 0.3)
    """Nominal centre of the blue box (near the learner)."""
    area_size: float = 0.2
    """Side of a (square) coloured area; areas are drawn on the table, not solid."""
    magenta_area: tuple[float, float] = (0.15, 0.65)
    """Centre of the magenta area (far from both boxes)."""
    cyan_area: tuple[float, float] = (0.75, 0.45)
    """Centre of the cyan area (close to both boxes)."""
    box_speed_bound: float = 0.6
    """No box moves faster (m/s; twice palm_speed, a pushed box reaches about 0.36): goal
    checks skip a box farther than this times control_period from both areas (verified)."""
    touch_tol: float = 0.005
    """A palm touches a box when the gap between them is at most this."""
    detour_margin: float = 0.025
    """Clearance a reaching palm keeps from the other box when it detours around it."""
    collision_slop: float = 0.001
    """pymunk's allowed overlap of shapes (its default 0.1 is far too large in metres)."""
    substeps: int = 6
    """Physics steps per control period (step = control_period / substeps, at most 1/30 s)."""
    solver_iterations: int = 10
    """pymunk solver iterations per physics step."""
    control_period: float = 0.2
    """Seconds per control period (one decision, one observation step)."""
    episode_steps: int = 60
    """Control periods of a learning or evaluation episode (12 s)."""
    bins: int = 30
    """Bins per state variable."""
    distance_range: float = 1.45
    """Upper end of every state variable's range (about the table's diagonal)."""
    observe_sigma: float = 0.01
    """Standard deviation (m) of the observer's Gaussian error on every point it sees."""
    eval_palm_x: tuple[float, ...] = (0.2, 0.6, 1.0)
    """Evaluation palm positions along x."""
    eval_palm_y: tuple[float, ...] = (0.06, 0.13, 0.20)
    """Evaluation palm positions along y on the learner's side (mirrored to
    table_depth - y for the other player)."""
    eval_shift: float = 0.05
    """Evaluation box patterns shift one box by this along +x, -x, +y or -y."""
    start_jitter: float = 0.03
    """Random starts move each box from its nominal centre by up to this along x and y."""
    start_clearance: float = 0.01
    """Least gap between a starting palm and a box (a palm placed closer is moved out)."""

    def __post_init__(self):
        check_fields(self, points=_TT_POINTS, lists=("eval_palm_x", "eval_palm_y"),
                     integers=_TT_INTEGERS, ranges=_TT_RANGES, may_be_low=_TT_MAY_BE_ZERO)
        if self.control_period / self.substeps > 1 / 30 + 1e-12:
            raise ReproError(
                f"physics step {self.control_period / self.substeps:.4g} s exceeds "
                "1/30 s; raise substeps", key="substeps"
            )
        _tabletop_cross_checks(self)


# Meaningful ranges (metres, seconds, kilograms); the upper ends lie far beyond any sensible
# table, so a value past one is a typo.
_TT_RANGES = {
    "table_width": (0.0, 20.0), "table_depth": (0.0, 20.0), "wall_thickness": (0.0, 5.0),
    "palm_radius": (0.0, 1.0), "palm_mass": (0.0, 1e3), "palm_speed": (0.0, 20.0),
    "palm_force": (0.0, 1e5), "servo_rate": (0.0, 1e3), "box_size": (0.0, 2.0),
    "box_mass": (0.0, 1e3), "floor_mu": (0.0, 10.0), "contact_friction": (0.0, 10.0),
    "elasticity": (0.0, 1.0), "area_size": (0.0, 10.0), "box_speed_bound": (0.0, 100.0),
    "touch_tol": (0.0, 0.5), "detour_margin": (0.0, 1.0), "collision_slop": (0.0, 0.1),
    "control_period": (0.0, 5.0), "distance_range": (0.0, 1e3), "observe_sigma": (0.0, 1.0),
    "eval_shift": (0.0, 1.0), "start_jitter": (0.0, 1.0), "start_clearance": (0.0, 1.0),
}
_TT_POINTS = ("learner_rest", "other_rest", "red_box", "blue_box", "magenta_area", "cyan_area")
_TT_MAY_BE_ZERO = {"floor_mu", "contact_friction", "elasticity", "detour_margin",
                   "observe_sigma", "eval_shift", "start_jitter", "start_clearance"}
_TT_INTEGERS = {"substeps": (1, 200), "solver_iterations": (1, 1000),
                "episode_steps": (1, 100000), "bins": (1, 1000)}


def _tabletop_cross_checks(p: TabletopParams) -> None:
    """What a physicist would check: palms, boxes and areas lie on the table, the boxes
    (shifted and jittered as far as evaluation and random starts move them) stay apart and
    off both areas, the state range spans the table, and a pushed box cannot outrun the
    speed bound the goal checks rely on."""
    W, D, r = p.table_width, p.table_depth, p.palm_radius
    if 2 * r >= min(W, D) / 2:
        raise ReproError("palms this large do not fit the table", key="palm_radius")
    for name in ("learner_rest", "other_rest"):
        x, y = getattr(p, name)
        if not (r - 1e-9 <= x <= W - r + 1e-9 and r - 1e-9 <= y <= D - r + 1e-9):
            raise ReproError(f"{[x, y]}: the palm would stick out of the table", key=name)
    move = p.eval_shift + p.start_jitter
    h = p.box_size / 2
    for name in ("red_box", "blue_box"):
        x, y = getattr(p, name)
        if not (h + move <= x <= W - h - move and h + move <= y <= D - h - move):
            raise ReproError(f"{[x, y]}: the box (moved up to eval_shift + start_jitter) would "
                             "leave the table", key=name)
    (rx, ry), (bx, by) = p.red_box, p.blue_box
    if max(abs(rx - bx), abs(ry - by)) <= p.box_size + 2 * move:
        raise ReproError("red_box and blue_box would overlap", key="blue_box")
    ha = p.area_size / 2
    for name in ("magenta_area", "cyan_area"):
        x, y = getattr(p, name)
        if not (ha <= x <= W - ha and ha <= y <= D - ha):
            raise ReproError(f"{[x, y]}: the area is not on the table", key=name)
        for box in ("red_box", "blue_box"):
            bx_, by_ = getattr(p, box)
            if max(abs(bx_ - x), abs(by_ - y)) <= ha + move:
                raise ReproError(f"{box} starts on {name}: its behaviors would succeed at once",
                                 key=box)
    (mx, my), (cx, cy) = p.magenta_area, p.cyan_area
    if max(abs(mx - cx), abs(my - cy)) < p.area_size:
        raise ReproError("magenta_area and cyan_area overlap", key="cyan_area")
    for name, values, hi in (("eval_palm_x", p.eval_palm_x, W - r),
                             ("eval_palm_y", p.eval_palm_y, D / 2)):
        for i, v in enumerate(values):
            if not r <= v <= hi:
                raise ReproError(f"{v:g} is outside [{r:g}, {hi:g}] (the palm on the learner's "
                                 "half of the table)", key=f"{name}.{i}")
    if p.touch_tol >= p.box_size / 2:
        raise ReproError("must be well below box_size", key="touch_tol")
    if p.collision_slop >= r / 2:
        raise ReproError("must be well below palm_radius", key="collision_slop")
    if p.box_speed_bound < p.palm_speed:
        raise ReproError("below palm_speed: a pushed box moves as fast as the palm, and the "
                         "goal checks would miss it", key="box_speed_bound")
    diag = math.hypot(W, D)
    if not diag / 2 <= p.distance_range <= 10 * diag:
        raise ReproError(f"must lie between half and ten times the table diagonal "
                         f"({diag / 2:.3g}..{10 * diag:.3g} m)", key="distance_range")
