"""The tabletop world: two players, two boxes and two coloured areas on a table (pymunk physics).

Reproduces the setting of the experiment with two simulated humanoids in Takahashi, Tamura and
Asada, "Mutual Development of Behavior Acquisition and Recognition based on Value System"
(section III-E), with the layout this module's docstring states (the paper gives none).
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from repro.errors import ReproError
from repro.worlds import fastpath, geometry
from repro.worlds.base import Behavior, Command, Frame, Placement, Shape, Variable, noisy_frame
from repro.worlds.params import check_actor, point
from repro.worlds.tabletop_geometry import (
    add,
    along,
    box_dist,
    detour,
    hits,
    in_area,
    in_areas,
)
from repro.worlds.tabletop_params import TabletopParams

ACTIONS = ("reach_red", "reach_blue", "pull_to_magenta", "pull_to_cyan")
REACH_RED, REACH_BLUE, PULL_TO_MAGENTA, PULL_TO_CYAN = range(4)
RED, BLUE = 0, 1  # box indices
MAGENTA, CYAN = 0, 1  # area indices
# behavior index -> (box, area, reach action, pull action)
_TASKS = (
    (RED, MAGENTA, REACH_RED, PULL_TO_MAGENTA),
    (RED, CYAN, REACH_RED, PULL_TO_CYAN),
    (BLUE, MAGENTA, REACH_BLUE, PULL_TO_MAGENTA),
    (BLUE, CYAN, REACH_BLUE, PULL_TO_CYAN),
)
_BOX_KEYS = ("red_box", "blue_box")


class TabletopWorld:
    """Two players reach for boxes on a table and pull them onto coloured areas.

    **Description.** A table seen from above, x in [0, 1.2] (left-right for the learner), y in
    [0, 0.8] (the learner sits at y = 0, the other player opposite at y = 0.8), walled along
    its edges so nothing leaves it. On it lie a red and a blue box, and two coloured areas are
    drawn on it (not solid): cyan, close to both boxes, and magenta, far from both. The red box
    lies far from the learner, so red-box behaviors take the learner long and blue-box ones do
    not (paper: section III-E and Fig. 14). One player acts at a time; the idle one's palm
    rests at its table edge, out of the way of a carried box.

    **Bodies and units.** Metres, seconds, kilograms. Palms: discs of radius ``palm_radius``
    (0.04), mass ``palm_mass``, top speed ``palm_speed`` (0.3 m/s). Each is driven by a
    kinematic control body through force-capped pivot and gear joints (``geometry.add_drive``);
    here the pivot also corrects position at up to ``palm_speed``, so the control body is a
    target the palm servos to. Boxes: ``box_size`` (0.08) squares of mass ``box_mass`` (0.5)
    with infinite moment (they never turn, so a box is fully given by its centre), braked by
    floor friction (a pivot joint to the static body capped at ``floor_mu * m * g``). A grasp is
    a pivot joint between palm and box that switches their collision off.

    **Actions** (closed-loop controllers, recomputed at the start of every control period):

    ====  =================  ==============================================================
    0     reach_red          release any grasp; move to the red box's nearest point, going
                             around the blue box, and stop on contact
    1     reach_blue         the same for the blue box (going around the red one)
    2     pull_to_magenta    if no box is grasped and the palm touches one (red first), grasp
                             it; steer the grasped box's centre to the magenta centre; with
                             nothing grasped, move the palm toward the magenta centre
    3     pull_to_cyan       the same toward the cyan centre
    ====  =================  ==============================================================

    ``None`` (no action): the palm stands still; a grasp is kept. A pull grasps only at the
    start of a period (touching: gap at most ``touch_tol``); a palm moving with nothing
    grasped pushes whatever lies in its way, with at most ``palm_force``.

    **State variables** (from the acting palm's centre; 30 bins each over [0, 1.45] m):

    =========  ======================================================
    d_red      distance to the red box's nearest point (0 inside it)
    d_blue     distance to the blue box's nearest point
    d_magenta  distance to the magenta area's centre
    d_cyan     distance to the cyan area's centre
    =========  ======================================================

    **Behaviors and goals** (goal: the box's centre inside the area, edges included):
    ``red_to_magenta`` (d_red, d_magenta), ``red_to_cyan`` (d_red, d_cyan),
    ``blue_to_magenta`` (d_blue, d_magenta), ``blue_to_cyan`` (d_blue, d_cyan).

    **Frames** carry ``palm`` (the acting palm), ``red_box`` and ``blue_box`` (centres).

    **Starting state.** A placement gives the acting palm and the two box centres. Evaluation:
    81 placements, the palm at x in {0.2, 0.6, 1.0} and y in {0.06, 0.13, 0.20} (the other
    player: y mirrored to 0.8 - y) times 9 box patterns (nominal, or one box moved by 0.05
    along +x, -x, +y or -y); a palm that would then overlap a box (this happens only on the
    other player's side, next to the red box) is moved out the shortest way to a gap of
    ``start_clearance``. Random starts: each box at its nominal centre jittered uniformly by
    up to 0.03 along x and y, the palm uniform over the acting player's half of the table
    (drawn again while closer than ``start_clearance`` to a box). No start has a box in an area.

    **Episode end.** ``episode_steps`` (60) control periods of ``control_period`` (0.2 s),
    i.e. 12 s, or earlier when the practiced behavior's goal holds. Goals are checked at every
    physics step, skipping only a box that cannot reach an area within the period (farther
    than ``box_speed_bound * control_period``; each period verifies the box kept to it), since
    reading positions through pymunk costs more than this small scene's physics.

    **Observer.** Gaussian error of ``observe_sigma`` (0.01 m) on every point seen, about one
    fifth of a state bin (0.048 m): it blurs bin edges without swamping the state (the soccer
    world's 0.05 m is the same fraction of its field). Frames are already in the
    demonstrator's view (distances from its own palm), so no further mapping is needed.

    **Parameters.** ``TabletopWorld.Params`` (fields and one-line docs there).
    """

    Params = TabletopParams
    name = "tabletop"
    frame_keys = ("palm", "red_box", "blue_box")
    actions = ACTIONS

    def __init__(self, params: TabletopParams | None = None):
        p = params if params is not None else TabletopParams()
        self.params = p
        self.control_period = float(p.control_period)
        self.episode_steps = int(p.episode_steps)
        self.variables = tuple(
            Variable(n, 0.0, float(p.distance_range), int(p.bins))
            for n in ("d_red", "d_blue", "d_magenta", "d_cyan")
        )
        self.behaviors = (
            Behavior("red_to_magenta", ("d_red", "d_magenta")),
            Behavior("red_to_cyan", ("d_red", "d_cyan")),
            Behavior("blue_to_magenta", ("d_blue", "d_magenta")),
            Behavior("blue_to_cyan", ("d_blue", "d_cyan")),
        )
        self._h = p.box_size / 2
        self._ha = p.area_size / 2
        self._areas = (p.magenta_area, p.cyan_area)

    # ---- pure functions of a frame ---------------------------------------------------------

    def state_vars(self, frame: Frame) -> np.ndarray:
        """``(d_red, d_blue, d_magenta, d_cyan)`` of ``frame``, shape (4,), metres."""
        px, py = frame["palm"]
        rx, ry = frame["red_box"]
        bx, by = frame["blue_box"]
        return np.array(self._state_xy(float(px), float(py), float(rx), float(ry), float(bx),
                                       float(by)))

    def _state_xy(self, px, py, rx, ry, bx, by) -> tuple[float, float, float, float]:
        (mx, my), (cx, cy) = self._areas
        return (
            box_dist(px, py, rx, ry, self._h),
            box_dist(px, py, bx, by, self._h),
            math.hypot(px - mx, py - my),
            math.hypot(px - cx, py - cy),
        )

    def goals(self, frame: Frame) -> np.ndarray:
        """Goal predicates of ``frame`` in ``behaviors`` order, bool array of shape (4,)."""
        rx, ry = frame["red_box"]
        bx, by = frame["blue_box"]
        return np.array(
            in_areas(float(rx), float(ry), float(bx), float(by), self._areas, self._ha), dtype=bool
        )

    def touching(self, frame: Frame, box: str) -> bool:
        """Whether the palm of ``frame`` touches box ``box`` (``"red_box"``/``"blue_box"``)."""
        px, py = frame["palm"]
        bx, by = frame[box]
        gap = box_dist(px, py, bx, by, self._h) - self.params.palm_radius
        return gap <= self.params.touch_tol

    # ---- starts ----------------------------------------------------------------------------

    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        """The 81 evaluation placements for ``actor`` (palm grid outer, x then y; the 9 box
        patterns inner: nominal, red +x, -x, +y, -y, blue +x, -x, +y, -y)."""
        check_actor(actor)
        p = self.params
        s = p.eval_shift
        shifts = ((0.0, 0.0), (s, 0.0), (-s, 0.0), (0.0, s), (0.0, -s))
        patterns = [(p.red_box, p.blue_box)]
        patterns += [(add(p.red_box, d), p.blue_box) for d in shifts[1:]]
        patterns += [(p.red_box, add(p.blue_box, d)) for d in shifts[1:]]
        out = []
        for x in p.eval_palm_x:
            for y in p.eval_palm_y:
                palm = (x, y) if actor == "learner" else (x, p.table_depth - y)
                for red, blue in patterns:
                    out.append(Placement((self._clear(palm, (red, blue)), red, blue)))
        return out

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        """Boxes jittered around their nominal centres, then the palm uniform over ``actor``'s
        half of the table, redrawn while it is closer than ``start_clearance`` to a box."""
        check_actor(actor)
        p = self.params
        j = p.start_jitter
        red = tuple(float(v) for v in np.add(p.red_box, rng.uniform(-j, j, 2)))
        blue = tuple(float(v) for v in np.add(p.blue_box, rng.uniform(-j, j, 2)))
        r = p.palm_radius
        half = p.table_depth / 2
        ylo, yhi = (r, half) if actor == "learner" else (half, p.table_depth - r)
        for _ in range(100):
            palm = (float(rng.uniform(r, p.table_width - r)), float(rng.uniform(ylo, yhi)))
            if self._clearance(palm, (red, blue)) >= p.start_clearance:
                break
        else:  # practically unreachable; keep the rollout valid anyway
            palm = self._clear(palm, (red, blue))
        return Placement((palm, red, blue))

    def _clearance(self, palm, boxes) -> float:
        return min(box_dist(*palm, *b, self._h) for b in boxes) - self.params.palm_radius

    def _clear(self, palm, boxes) -> tuple[float, float]:
        """``palm`` moved the shortest way out of any box it would overlap, to a gap of
        ``start_clearance``."""
        p = self.params
        want = p.palm_radius + p.start_clearance
        x, y = palm
        for _ in range(3):
            for bx, by in boxes:
                dx, dy = x - bx, y - by
                ox, oy = abs(dx) - self._h, abs(dy) - self._h
                d = box_dist(x, y, bx, by, self._h)
                if d >= want - 1e-12:
                    continue
                if ox > 0 and oy > 0:  # off a corner: along the corner's diagonal
                    k = want / d
                    x = bx + math.copysign(self._h + ox * k, dx)
                    y = by + math.copysign(self._h + oy * k, dy)
                elif ox >= oy:  # beside a vertical face (or inside, nearest to one)
                    x = bx + math.copysign(self._h + want, dx if dx else 1.0)
                else:
                    y = by + math.copysign(self._h + want, dy if dy else 1.0)
        return (x, y)

    # ---- rollouts --------------------------------------------------------------------------

    def new_episode(self, placement: Placement, actor: str = "learner") -> TabletopEpisode:
        """A fresh rollout (new ``pymunk.Space``) from ``placement`` = (acting palm, red box
        centre, blue box centre); the idle player's palm rests at its table edge."""
        check_actor(actor)
        return TabletopEpisode(self, placement, actor)

    def observe(self, frame: Frame, rng: np.random.Generator) -> Frame:
        """``frame`` with independent Gaussian error (``observe_sigma``) on every coordinate,
        drawn in ``frame_keys`` order."""
        return noisy_frame(frame, self.frame_keys, self.params.observe_sigma, rng)

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        """Reach the behavior's box; once the palm touches it, pull it to the area (phase 1).
        The switch is decided from the frame alone: touching the box means pull (the pull
        grasps it if a noisy action released it), not touching means reach."""
        box, _, reach, pull = _TASKS[behavior]
        if self.touching(frame, _BOX_KEYS[box]):
            return pull, 1
        return reach, 0

    # ---- picture ---------------------------------------------------------------------------

    def sketch(self, frame: Frame, actor: str = "other") -> list[Shape]:
        """Table, areas, boxes and palms of ``frame`` (the acting palm lettered by ``actor``,
        the idle one at its resting place), back to front."""
        p = self.params
        ha, h = self._ha, self._h
        out = [Shape("rect", (0.0, 0.0), (p.table_width, p.table_depth), fill=(232, 220, 196),
                     edge=(107, 90, 62), width=2)]
        for (cx, cy), colour in zip(self._areas, ((255, 166, 255), (166, 255, 255)),
                                    strict=True):
            out.append(Shape("rect", (cx - ha, cy - ha), (p.area_size, p.area_size),
                             fill=colour))
        for key, colour in zip(_BOX_KEYS, ((255, 0, 0), (0, 0, 255)), strict=True):
            bx, by = (float(v) for v in frame[key])
            out.append(Shape("rect", (bx - h, by - h), (p.box_size, p.box_size), fill=colour,
                             edge=(0, 0, 0)))
        colours = {"learner": (242, 201, 160), "other": (160, 160, 160)}
        for who, xy in self._palms(frame, actor):
            out.append(Shape("disc", xy, (p.palm_radius, p.palm_radius), fill=colours[who],
                             edge=(0, 0, 0), label=who[0].upper(), ink=(0, 0, 0)))
        return out

    def _palms(self, frame: Frame, actor: str):
        """(who, (x, y)) of both palms: the frame's ``palm`` is ``actor``'s, the idle one
        rests at its table edge."""
        check_actor(actor)
        p = self.params
        idle = "learner" if actor == "other" else "other"
        rest = p.learner_rest if idle == "learner" else p.other_rest
        return ((idle, tuple(rest)), (actor, tuple(float(v) for v in frame["palm"])))

    # ---- extent and drive ------------------------------------------------------------------

    @property
    def top_speed(self) -> float:
        """A palm's top speed, m/s (``palm_speed``)."""
        return float(self.params.palm_speed)

    grasps = True  # ``Command.grasp`` takes or holds a box the palm touches

    def extent(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Every point stays on the table or in its walls: x in [-2 wall_thickness,
        table_width + 2 wall_thickness], y likewise with table_depth, metres."""
        p = self.params
        t = p.wall_thickness
        return (-2 * t, p.table_width + 2 * t), (-2 * t, p.table_depth + 2 * t)

    def view(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The table with a 0.03 m margin, metres."""
        p = self.params
        return (-0.03, p.table_width + 0.03), (-0.03, p.table_depth + 0.03)


class TabletopEpisode:
    """One tabletop rollout in its own fresh ``pymunk.Space``; the grasp lives here."""

    def __init__(self, world: TabletopWorld, placement: Placement, actor: str):
        p = world.params
        self.world = world
        self.actor = actor
        self.time = 0.0
        self._n = 0  # physics steps taken
        self.dt = self._dt = p.control_period / p.substeps  # physics step, seconds
        self.substeps = self._substeps = p.substeps  # physics steps per control period
        self._h = world._h
        self._ha = world._ha
        self._areas = world._areas
        self._bound = p.box_speed_bound
        self.speed_bound_violations = 0  # periods where an unwatched box outran the bound
        self._watch = world._ha + p.box_speed_bound * p.control_period
        try:
            palm, red, blue = (point("placement", tuple(q)) for q in placement.points)
        except (TypeError, ValueError):
            raise ReproError("placement: expected three points (palm, red box, blue box)") from None
        rest = p.other_rest if actor == "learner" else p.learner_rest

        space = geometry.new_space(p.collision_slop, p.solver_iterations)
        self.space = self._space = space  # this rollout's own pymunk.Space
        self._stepper = fastpath.stepper(space)
        # After the first period nothing is pending: no body or shape is added again, and the
        # grasp joint is added and removed between steps, which pymunk does at once.
        self._settled = fastpath.settled_stepper(space)
        w, d, t = p.table_width, p.table_depth, p.wall_thickness
        self._walls = geometry.static_walls(space, segments=tuple((a, b, t) for a, b in (
            ((-t, -t), (w + t, -t)),
            ((w + t, -t), (w + t, d + t)),
            ((w + t, d + t), (-t, d + t)),
            ((-t, d + t), (-t, -t)),
        )), elasticity=p.elasticity, friction=p.contact_friction)
        self._palm, self._drive = self._palm_body(palm)
        self._idle, _ = self._palm_body(rest)
        self._boxes = (self._box_body(red), self._box_body(blue))
        # live readings of the palm and box positions (in place when the fast path is on)
        self._views = tuple(fastpath.position_view(b) for b in (self._palm, *self._boxes))
        self._grasp: tuple[int, pymunk.PivotJoint] | None = None

    def _palm_body(self, position):
        p = self.world.params
        body, _ = geometry.dynamic_circle(
            space=self._space,
            position=position,
            radius=p.palm_radius,
            mass=p.palm_mass,
            elasticity=p.elasticity,
            friction=p.contact_friction,
        )
        drive = geometry.add_drive(
            self._space,
            body,
            max_force=p.palm_force,
            max_torque=p.palm_force * p.palm_radius,
            turn_rate=1.0,
        )
        # Position servo: the pivot pulls the palm toward the control body's position at up to
        # palm_speed (m/s), with error decaying at servo_rate (1/s) near the target.
        drive.pivot.max_bias = p.palm_speed
        drive.pivot.error_bias = math.exp(-p.servo_rate)
        return body, drive

    def _box_body(self, position):
        p = self.world.params
        body, _ = geometry.dynamic_box(
            self._space,
            position,
            (p.box_size, p.box_size),
            p.box_mass,
            p.elasticity,
            p.contact_friction,
        )
        body.moment = math.inf  # never turns: axis-aligned, given by its centre
        # Floor friction: pivot to the static body, velocity only, capped at mu*m*g. (No gear
        # joint: with an infinite moment it would divide zero by zero.)
        friction = pymunk.PivotJoint(self._space.static_body, body, (0.0, 0.0), (0.0, 0.0))
        friction.max_bias = 0.0
        friction.max_force = p.floor_mu * p.box_mass * geometry.GRAVITY
        self._space.add(friction)
        return body

    # ---- observation -----------------------------------------------------------------------

    def frame(self) -> Frame:
        """True positions now: the acting palm and the two box centres, arrays of shape (2,)."""
        palm, red, blue = self._views
        return {
            "palm": np.array(palm, dtype=float),
            "red_box": np.array(red, dtype=float),
            "blue_box": np.array(blue, dtype=float),
        }

    def state(self) -> tuple[float, ...]:
        """The state variables now, the floats of ``world.state_vars(self.frame())`` as a
        tuple (read in place, no frame built)."""
        (px, py), (rx, ry), (bx, by) = self._views
        return self.world._state_xy(px, py, rx, ry, bx, by)

    @property
    def grasped(self) -> str | None:
        """The frame key of the grasped box, or ``None``."""
        return None if self._grasp is None else _BOX_KEYS[self._grasp[0]]

    # ---- control ---------------------------------------------------------------------------

    def step(self, action: int | Command | None, stop_on: int | None = None) -> np.ndarray:
        """One control period of ``action`` (``None``: stand still, grasp kept; a
        ``Command``: drive and grasp as it says); ends early at
        the physics step where behavior ``stop_on``'s goal holds. Returns the goal flags
        latched over the period, bool array of shape (4,)."""
        return np.array(self._period(action, stop_on, True, True), dtype=bool)

    def advance(self, action: int | Command | None, goal: int) -> bool:
        """``step(action, stop_on=goal)`` checking at the substeps only the box of behavior
        ``goal`` (red for 0 and 1, blue for 2 and 3): the same physics, the same substep to stop
        at; returns whether ``goal``'s predicate held in the period."""
        red = goal < 2
        return self._period(action, goal, red, not red)[goal]

    def _period(self, action, stop_on, check_red: bool, check_blue: bool):
        """The period of ``step``, checking at the substeps the boxes asked for (of those that
        can reach an area); returns the latched flags (f0, f1, f2, f3), those of a box not
        asked for left False unless its end-of-period check sets them."""
        palm_at, red_at, blue_at = self._views
        px, py = palm_at
        rx, ry = r0 = tuple(red_at)  # copies: the views follow the bodies
        bx, by = b0 = tuple(blue_at)
        self._drive.control.position = self._target(action, px, py, rx, ry, bx, by)
        # Goal checks every physics step, for each box that can reach an area this period (a box
        # farther than box_speed_bound * period from both cannot; verified below).
        magenta, cyan = self._areas
        w = self._watch  # half-side of an area grown by the reach of one period
        watch_r = in_area(rx, ry, magenta, w) or in_area(rx, ry, cyan, w)
        watch_b = in_area(bx, by, magenta, w) or in_area(bx, by, cyan, w)
        space_step, dt, n = self._settled if self._n else self._stepper, self._dt, self._substeps
        f0 = f1 = f2 = f3 = False
        g0 = g1 = g2 = g3 = False
        # a watched box not asked for is neither checked nor end-checked: its flags are unused
        check_r, check_b = watch_r and check_red, watch_b and check_blue
        if not (check_r or check_b):
            for _ in range(n):
                space_step(dt)
            k = n
        else:
            ha = self._ha
            for k in range(1, n + 1):  # noqa: B007 (k is the steps taken)
                space_step(dt)
                if check_r:
                    rx, ry = red_at
                    g0, g1 = in_area(rx, ry, magenta, ha), in_area(rx, ry, cyan, ha)
                    f0, f1 = f0 or g0, f1 or g1
                if check_b:
                    bx, by = blue_at
                    g2, g3 = in_area(bx, by, magenta, ha), in_area(bx, by, cyan, ha)
                    f2, f3 = f2 or g2, f3 or g3
                if stop_on is not None and (g0, g1, g2, g3)[stop_on]:
                    break
        self._n += k
        self.time = self._n * dt
        limit = self._bound * k * dt + 1e-9
        for i, (at, (x0, y0), watched) in enumerate(((red_at, r0, watch_r),
                                                      (blue_at, b0, watch_b))):
            if watched:
                continue
            x1, y1 = at
            if math.hypot(x1 - x0, y1 - y0) > limit:
                # A box flung faster than the bound (rare: squeezed between palm and box) may
                # have crossed an area unchecked; its end position is still checked, and the
                # episode counts the event so a study can report it rather than crash.
                self.speed_bound_violations += 1
                in_m, in_c = in_area(x1, y1, magenta, self._ha), in_area(x1, y1, cyan, self._ha)
                if i == 0:
                    f0, f1 = f0 or in_m, f1 or in_c
                else:
                    f2, f3 = f2 or in_m, f3 or in_c
        return f0, f1, f2, f3

    def _target(self, action, px, py, rx, ry, bx, by) -> tuple[float, float]:
        """Where the palm servos to during this period (clamped inside the table), given the
        palm (px, py) and the box centres (rx, ry) and (bx, by) now."""
        p = self.world.params
        if action is None:
            return (px, py)
        if isinstance(action, Command):
            return self._command_target(action, px, py, ((rx, ry), (bx, by)))
        action = int(action)
        centres = ((rx, ry), (bx, by))
        self._grasp_step(action, px, py, centres)
        if action in (REACH_RED, REACH_BLUE):
            box = RED if action == REACH_RED else BLUE
            tx, ty = self._reach_target(px, py, centres[box], centres[1 - box])
        else:
            ax, ay = self._areas[MAGENTA if action == PULL_TO_MAGENTA else CYAN]
            if self._grasp is None:
                tx, ty = ax, ay
            else:
                gx, gy = centres[self._grasp[0]]
                tx, ty = ax + (px - gx), ay + (py - gy)
        r = p.palm_radius
        return (min(max(tx, r), p.table_width - r), min(max(ty, r), p.table_depth - r))

    def _command_target(self, command: Command, px: float, py: float, centres):
        """The servo target of a person's ``Command``: a period's travel plus the servo's
        slack ahead along its velocity (capped at ``palm_speed``), so the palm runs at that
        speed; grasp taken (where touching) or released as it says."""
        p = self.world.params
        if not command.grasp:
            self._release()
        elif self._grasp is None:
            self._try_grasp(px, py, centres)
        k = min(1.0, p.palm_speed / (math.hypot(command.vx, command.vy) or 1.0))
        ahead = k * (p.control_period + 1.0 / p.servo_rate)
        r = p.palm_radius
        tx, ty = px + command.vx * ahead, py + command.vy * ahead
        return (min(max(tx, r), p.table_width - r), min(max(ty, r), p.table_depth - r))

    def _grasp_step(self, action: int, px: float, py: float, centres) -> None:
        """What ``action`` does to the grasp before the palm moves: a reach lets go, a pull
        takes the box it touches if it holds none."""
        if action in (REACH_RED, REACH_BLUE):
            self._release()
        elif action in (PULL_TO_MAGENTA, PULL_TO_CYAN):
            if self._grasp is None:
                self._try_grasp(px, py, centres)
        else:
            raise ValueError(f"tabletop: unknown action {action!r} (0..3)")

    def _try_grasp(self, px: float, py: float, centres) -> None:
        p = self.world.params
        for i, (bx, by) in enumerate(centres):  # red first
            body = self._boxes[i]
            if box_dist(px, py, bx, by, self._h) - p.palm_radius <= p.touch_tol:
                joint = pymunk.PivotJoint(self._palm, body, (px, py))
                joint.collide_bodies = False
                self._space.add(joint)
                self._grasp = (i, joint)
                return

    def _release(self) -> None:
        if self._grasp is not None:
            self._space.remove(self._grasp[1])
            self._grasp = None

    def _reach_target(self, px: float, py: float, box, other) -> tuple[float, float]:
        """The next point on the way to contact with ``box``: the contact point (palm centre one
        radius out from the box's nearest point) or a carrot along the detour around the other
        box, one period's travel plus the servo's slack ahead."""
        p = self.world.params
        h, r = self._h, p.palm_radius
        bx, by = box
        qx, qy = min(max(px, bx - h), bx + h), min(max(py, by - h), by + h)  # nearest point
        ux, uy = px - qx, py - qy
        n = math.hypot(ux, uy)
        if n < 1e-9:  # palm centre on or in the box (only under deep overlap)
            ux, uy = px - bx, py - by
            n = math.hypot(ux, uy) or 1.0
        gx, gy = qx + r * ux / n, qy + r * uy / n
        ox, oy = other
        # Obstacle: the other box grown by the palm radius and a margin, shrunk if needed so
        # that neither end of the path lies inside it.
        e = h + r + p.detour_margin
        e = min(e, max(abs(px - ox), abs(py - oy)) - 1e-6, max(abs(gx - ox), abs(gy - oy)) - 1e-6)
        if e <= h or not hits(px, py, gx, gy, ox, oy, e - 1e-7):
            return (gx, gy)
        path = detour(px, py, gx, gy, ox, oy, e)
        if path is None:
            return (gx, gy)
        lookahead = p.palm_speed * (p.control_period + 1.0 / p.servo_rate)
        return along(path, lookahead)


__all__ = ["ACTIONS", "TabletopEpisode", "TabletopParams", "TabletopWorld"]
