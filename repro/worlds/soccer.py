"""The soccer world of the paper's section III (two robots and a ball, seen from above)."""

from __future__ import annotations

import functools
import importlib.machinery
import importlib.util
import itertools
import math
import types
from pathlib import Path

import numpy as np

from repro.palette import ROBOT_COLORS, rgb255
from repro.worlds import fastpath, geometry, soccer_control
from repro.worlds.base import Behavior, Command, Frame, Placement, Shape, Variable, noisy_frame
from repro.worlds.params import check_actor
from repro.worlds.soccer_control import (  # noqa: F401 - the actions are part of this API
    ACTIONS,
    APPROACH_BALL,
    APPROACH_GOAL,
    APPROACH_TEAMMATE,
    BALL_TO_GOAL,
    BALL_TO_TEAMMATE,
    PASS,
    SHOOT,
    TO_GOAL,
    TO_TEAMMATE,
    angle_between,
    wrap_angle,
)
from repro.worlds.soccer_params import BALL_ACTIONS, MAX_SUBSTEPS, SoccerParams  # noqa: F401

BEHAVIORS = (
    Behavior("approach_ball", ("d_b",)),
    Behavior("approach_goal", ("d_g",)),
    Behavior("approach_teammate", ("d_r",)),
    Behavior("shoot", ("d_b", "d_g", "theta_bg")),
    Behavior("pass", ("d_b", "d_r", "theta_br")),
)
class SoccerWorld:
    """Two omni-directional robots and a ball on a walled 6 x 4 m field with one goal.

    ## Description
    The soccer world of Takahashi, Tamura & Asada, "Mutual Development of Behavior Acquisition
    and Recognition based on Value System" (section III), simulated top-down with pymunk rigid
    bodies (``repro.worlds.geometry``). Two robots: the learner and the other robot, which is the
    learner's teammate and the demonstrator. One robot acts at a time; the other stands still.
    No kicker: a robot moves the ball by pushing it. Every episode is built in a fresh
    ``pymunk.Space`` (Chipmunk keeps solver state that an in-place reset would not clear).

    ## Bodies and units
    Metres, seconds, kilograms. Field x in [0, 6], y in [0, 4], walled; the goal mouth is the
    gap y in [1.3, 2.7] of the right wall (x = 6) with a walled goal box 0.4 m deep behind it;
    goal point (6, 2). Ball: disc r = 0.11, m = 0.45, rolling friction as floor joints with cap
    ``mu m g``, mu = 0.05, so a ball at 1 m/s rolls about 1 m. Robots: discs r = 0.25, m = 20,
    driven by a kinematic control body (velocity up to 1.0 m/s, drive force cap 400 N) and with a
    heading, turned toward where the robot watches. The robot standing still brakes with up to
    2000 N, so the actor cannot shove it about. Walls are solid blocks 0.5 m thick outside the
    field (a ball squeezed out between two robots can fly at several m/s; it dents a wall for a
    substep but never passes one). Elasticity 0.5 of every shape (pymunk uses the product of
    the two), collision slop 0.005 m, physics step 1/30 s: a control period of 0.2 s is 6
    substeps.

    ## Actions
    Closed-loop controllers, recomputed at the start of every control period (0.2 s):

    | index | name               | what it does                                                    |
    |-------|--------------------|-----------------------------------------------------------------|
    | 0     | `to_goal`          | drive to the goal point, watching it                            |
    | 1     | `to_teammate`      | drive to the teammate, watching it                              |
    | 2     | `ball_to_goal`     | get behind the ball, on its side away from (6.25, 2), circling  |
    |       |                    | around it, then push it there while within 0.2 rad of the line  |
    |       |                    | behind it, correcting sideways drift; watching the goal         |
    | 3     | `ball_to_teammate` | the same, pushing the ball to the teammate                      |

    Two readings of the two ball actions, ``ball_actions`` (the paper's section III lists
    "going in front of the ball while watching the goal / the teammate"):

    - ``position`` (default, the paper's words: "going in front of the ball"): the action only
      takes up the staging point behind the ball, on the line from the target through the ball,
      0.04 m from it, facing the target, and holds it (the robot stands still there, the ball
      untouched) for as long as the action is chosen. The ball travels when ``to_goal`` or
      ``to_teammate`` then drives on with the ball in front (dribbling by pushing); those two
      are the same under either reading and push whatever is in their way. The expert shoots and
      passes by the two-step sequence (position, then drive), switching back to positioning
      whenever the ball has slipped off its line; with 10% noise it succeeds from 99.4% of the
      504 placements for shoot and for pass, from either seat (100% for the approaches).
    - ``push``: as in the table, the action pushes the ball all the way, so one held action is
      the whole of shooting or passing (99.8% and 99.2% for the expert).

    Where the staging point behind the ball lies outside the field (ball near a wall), the push
    direction turns toward parallel with that wall, so the ball is not pinned against it; where
    it lies inside the standing robot (ball resting against it), the push turns away from that
    robot. The standing robot is an obstacle: drives to the goal and to the staging point
    swerve round it (0.15 m gap), and ``ball_to_goal`` pushes the ball past its side when it
    blocks the ball's line to the goal. A ball pinned in a corner stays lost (about 1% of the
    expert's passes end so). ``None`` makes the actor stand still.

    ## State variables
    From the acting robot's own view (the frame's ``demonstrator``), 11 bins each:

    | name       | meaning                                                     | range       |
    |------------|-------------------------------------------------------------|-------------|
    | `d_b`      | centre distance to the ball                                 | [0, 7.2] m  |
    | `d_g`      | centre distance to the goal point (6, 2)                    | [0, 7.2] m  |
    | `d_r`      | centre distance to the teammate                             | [0, 7.2] m  |
    | `theta_bg` | angle between the bearings to the ball and to the goal      | [0, pi] rad |
    | `theta_br` | angle between the bearings to the ball and to the teammate  | [0, pi] rad |

    ## Behaviors and goal predicates
    Checked at every physics substep, on positions only:

    | behavior            | variables             | goal holds when                          |
    |---------------------|-----------------------|------------------------------------------|
    | `approach_ball`     | d_b                   | robot-ball surface gap <= 0.05           |
    | `approach_goal`     | d_g                   | robot centre within 0.7 of (6, 2)        |
    | `approach_teammate` | d_r                   | robot-robot surface gap <= 0.1           |
    | `shoot`             | d_b, d_g, theta_bg    | ball centre inside the goal box          |
    | `pass`              | d_b, d_r, theta_br    | ball-teammate surface gap <= 0.05        |

    ## Starting state
    A ``Placement`` gives (actor, ball, teammate) positions. Evaluation: the field in 3 x 3
    cells with centres x in {1, 3, 5}, y in {2/3, 2, 10/3}; every ordered choice of three
    distinct cells (504, fixed order, the same for either actor). Learning and demonstration:
    three distinct random cells, each centre jittered uniformly by up to 0.3. Robots start at
    rest, heading +x; the ball at rest. ``actor="learner"``: the learner acts from points[0]
    and the other robot stands at points[2]; ``actor="other"``: the other robot acts from
    points[0] and the learner watches, standing at points[2].

    ## Episode end
    Decided by the caller: the practiced behavior's goal (``step(action, stop_on=b)`` ends the
    period at that substep), or ``episode_steps`` = 100 control periods (20 s).

    ## Observer model
    ``observe`` adds Gaussian noise (sigma 0.05 m) to every point of a frame that is already
    in the demonstrator's view: its teammate is the observer.

    ## Parameters
    Every number above is a field of ``SoccerWorld.Params`` (``SoccerParams``).
    """

    Params = SoccerParams
    name = "soccer"
    frame_keys = ("demonstrator", "ball", "teammate")
    behaviors = BEHAVIORS
    actions = ACTIONS

    def __init__(self, params: SoccerParams | None = None):
        p = params if params is not None else SoccerParams()
        self.params = p
        self.control_period = float(p.control_period)
        self.episode_steps = int(p.episode_steps)
        self.substeps = max(1, math.ceil(p.control_period / p.physics_dt - 1e-9))
        self.dt = p.control_period / self.substeps
        dmax = float(p.distance_max)
        self.variables = (
            Variable("d_b", 0.0, dmax, p.bins),
            Variable("d_g", 0.0, dmax, p.bins),
            Variable("d_r", 0.0, dmax, p.bins),
            Variable("theta_bg", 0.0, math.pi, p.bins),
            Variable("theta_br", 0.0, math.pi, p.bins),
        )
        # the controllers, goal predicates and state variables (soccer_control), compiled
        # where that module is built and passed its probe
        self._impl = rules_module()
        self.rules = self._impl.SoccerRules(p, self.control_period)
        self._reference_rules = self.rules if self._impl is reference_module() else None
        cells = [(x, y) for x in p.cell_x for y in p.cell_y]
        self._cells = tuple((float(x), float(y)) for x, y in cells)

    # ---- pure functions of a frame -------------------------------------------------------

    def state_vars(self, frame: Frame) -> np.ndarray:
        """``(d_b, d_g, d_r, theta_bg, theta_br)`` of ``frame``, shape (5,)."""
        dx, dy = frame["demonstrator"]
        bx, by = frame["ball"]
        tx, ty = frame["teammate"]
        return np.array(self.rules.state(float(dx), float(dy), float(bx), float(by),
                                         float(tx), float(ty)))

    def goals(self, frame: Frame) -> np.ndarray:
        """Goal predicates of ``frame`` in ``behaviors`` order, bool array of shape (5,)."""
        dx, dy = frame["demonstrator"]
        bx, by = frame["ball"]
        tx, ty = frame["teammate"]
        return _FLAGS[self.rules.flags(float(dx), float(dy), float(bx), float(by),
                                       float(tx), float(ty))].copy()

    def behind_ball(self, frame: Frame, target: str) -> bool:
        """Whether the actor of ``frame`` stands behind the ball for moving it to ``target``
        (``"goal"`` or ``"teammate"``; ``SoccerRules.behind``)."""
        if target not in ("goal", "teammate"):
            raise ValueError(f"target must be 'goal' or 'teammate', got {target!r}")
        px, py = (float(v) for v in frame["demonstrator"])
        bx, by = (float(v) for v in frame["ball"])
        ox, oy = (float(v) for v in frame["teammate"])
        return self.rules.behind(px, py, bx, by, ox, oy, target == "goal")

    def reference_rules(self):
        """This world's ``SoccerRules`` from the interpreted module (the reference), for
        episodes that cannot use the compiled period (the fast paths off)."""
        if self._reference_rules is None:
            self._reference_rules = reference_module().SoccerRules(self.params,
                                                                   self.control_period)
        return self._reference_rules

    def __reduce__(self):
        # rebuilt from its parameters (in a worker process: after that process's probe)
        return type(self), (self.params,)

    # ---- starts ----------------------------------------------------------------------------

    def evaluation_placements(self, actor: str = "learner") -> list[Placement]:
        """Every ordered (actor, ball, teammate) choice of three distinct cells, cells in
        x-major order; the field is symmetric, so both actors get the same list."""
        check_actor(actor)
        return [Placement(points=c) for c in itertools.permutations(self._cells, 3)]

    def random_placement(self, rng: np.random.Generator, actor: str = "learner") -> Placement:
        """Three distinct cells drawn with ``rng``, each centre jittered by up to ``jitter``."""
        check_actor(actor)
        idx = rng.choice(len(self._cells), size=3, replace=False)
        off = rng.uniform(-self.params.jitter, self.params.jitter, size=(3, 2))
        points = tuple(
            (self._cells[i][0] + float(o[0]), self._cells[i][1] + float(o[1]))
            for i, o in zip(idx, off)
        )
        return Placement(points=points)

    def new_episode(self, placement: Placement, actor: str = "learner") -> SoccerEpisode:
        """A fresh rollout from ``placement`` in a new ``pymunk.Space``."""
        check_actor(actor)
        return SoccerEpisode(self, placement, actor)

    # ---- observer and expert ---------------------------------------------------------------

    def observe(self, frame: Frame, rng: np.random.Generator) -> Frame:
        """``frame`` with independent Gaussian noise (``observation_sigma``) on every point,
        drawn in ``frame_keys`` order."""
        return noisy_frame(frame, self.frame_keys, self.params.observation_sigma, rng)

    def expert_action(self, behavior: int, frame: Frame, phase: int) -> tuple[int, int]:
        """The scripted expert: approach_goal = ``to_goal``, approach_teammate =
        ``to_teammate``, shoot = ``ball_to_goal``, pass = ``ball_to_teammate``; approach_ball =
        whichever push controller needs the shorter way round the ball, chosen at phase 0 and
        kept (phase 1: ``ball_to_goal``, phase 2: ``ball_to_teammate``).

        Under ``ball_actions="position"`` shoot and pass are the two-step sequence, decided
        afresh every period: while the robot is not behind the ball (``behind_ball``), take
        position (``ball_to_goal`` / ``ball_to_teammate``); once it is, drive on toward the
        target (``to_goal`` / ``to_teammate``) with the ball in front of it."""
        if behavior == APPROACH_GOAL:
            return TO_GOAL, phase
        if behavior == APPROACH_TEAMMATE:
            return TO_TEAMMATE, phase
        if behavior in (SHOOT, PASS):
            shoot = behavior == SHOOT
            if self.rules.position and self.behind_ball(frame, "goal" if shoot else "teammate"):
                return (TO_GOAL if shoot else TO_TEAMMATE), phase
            return (BALL_TO_GOAL if shoot else BALL_TO_TEAMMATE), phase
        if behavior != APPROACH_BALL:
            raise ValueError(f"no behavior {behavior} in soccer")
        if phase == 0:
            dx, dy = (float(v) for v in frame["demonstrator"])
            bx, by = (float(v) for v in frame["ball"])
            tx, ty = (float(v) for v in frame["teammate"])
            tgx, tgy = self.params.shoot_target
            cost = []
            for target in ((tgx, tgy), (tx, ty)):
                ux, uy = self.rules.push_direction(bx, by, *target, dx, dy)
                # angle still to go round the ball to reach the staging point behind it
                cost.append(abs(wrap_angle(math.atan2(-uy, -ux) - math.atan2(dy - by, dx - bx))))
            phase = 1 if cost[0] <= cost[1] else 2
        return (BALL_TO_GOAL if phase == 1 else BALL_TO_TEAMMATE), phase

    # ---- picture ---------------------------------------------------------------------------

    @property
    def top_speed(self) -> float:
        """The acting robot's top speed, m/s (``robot_speed``)."""
        return float(self.params.robot_speed)

    grasps = False  # a robot has no gripper: ``Command.grasp`` is ignored

    def extent(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Centres stay inside the walls' outer faces (solid blocks, no tunnelling): x in
        [-wall_thickness, field_length + goal_depth + wall_thickness], y in [-wall_thickness,
        field_width + wall_thickness], metres."""
        p = self.params
        t = p.wall_thickness
        return (-t, p.field_length + p.goal_depth + t), (-t, p.field_width + t)

    def view(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Field and goal box with a 0.3 m margin, metres."""
        p = self.params
        return (-0.3, p.field_length + p.goal_depth + 0.3), (-0.3, p.field_width + 0.3)

    def _walls(self) -> tuple[tuple[float, float, float, float], ...]:
        """The walls as pictures draw them, 0.1 m thick: (x, y, width, height) rectangles."""
        p = self.params
        L, W, t = p.field_length, p.field_width, 0.1
        return ((-t, -t, L + 2 * t, t), (-t, W, L + 2 * t, t), (-t, 0, t, W),
                (L, 0, t, p.goal_low), (L, p.goal_high, t, W - p.goal_high),
                (L, p.goal_low - t, p.goal_depth + t, t), (L, p.goal_high, p.goal_depth + t, t),
                (L + p.goal_depth, p.goal_low, t, p.goal_high - p.goal_low))

    @staticmethod
    def _robots(actor: str) -> tuple[tuple[str, str], ...]:
        """(frame key, who) of the two robots: the frame's demonstrator is ``actor``."""
        check_actor(actor)
        return (("demonstrator", actor), ("teammate", "learner" if actor == "other" else "other"))

    def sketch(self, frame: Frame, actor: str = "other") -> list[Shape]:
        """Field, goal box, walls, centre line, robots (learner blue, other magenta, lettered)
        and ball of ``frame``, back to front."""
        p = self.params
        L, W = p.field_length, p.field_width
        out = [Shape("rect", (0.0, 0.0), (L, W), fill=(90, 158, 75)),
               Shape("rect", (L, p.goal_low), (p.goal_depth, p.goal_high - p.goal_low),
                     fill=(232, 232, 232))]
        out += [Shape("rect", (x, y), (w, h), fill=(64, 64, 64)) for x, y, w, h in self._walls()]
        out.append(Shape("line", (L / 2, 0.0), (L / 2, W), edge=(255, 255, 255)))
        colours = {who: rgb255(c) for who, c in ROBOT_COLORS.items()}  # as in every picture
        for key, who in self._robots(actor):
            out.append(Shape("disc", _xy(frame[key]), (p.robot_radius, p.robot_radius),
                             fill=colours[who], edge=(0, 0, 0), label=who[0].upper()))
        out.append(Shape("disc", _xy(frame["ball"]), (p.ball_radius, p.ball_radius),
                         fill=(255, 140, 0), edge=(0, 0, 0)))
        return out


def _xy(point) -> tuple[float, float]:
    return float(point[0]), float(point[1])


class SoccerEpisode:
    """One rollout of ``SoccerWorld`` in its own ``pymunk.Space`` (see the world's docstring).

    ``space``, ``dt`` and ``substeps`` are public so a benchmark can time the bare physics."""

    def __init__(self, world: SoccerWorld, placement: Placement, actor: str, module=None):
        p = world.params
        points = placement.points
        if len(points) != 3:
            raise ValueError(f"soccer placement needs 3 points, got {len(points)}")
        self.world = world
        self.actor = actor
        self.dt = world.dt
        self.substeps = world.substeps
        space = geometry.new_space(p.collision_slop, p.solver_iterations)
        self.space = space
        self._stepper = fastpath.stepper(space)
        # after the first period nothing is pending: no body is ever added to the space again
        self._settled = fastpath.settled_stepper(space)
        e, f = p.elasticity, p.surface_friction
        self._walls = self._build_walls(space, p)
        (ax, ay), (bx, by), (tx, ty) = ((float(x), float(y)) for x, y in points)
        self.ball, _ = geometry.dynamic_circle(
            space, (bx, by), p.ball_radius, p.ball_mass, e, f)
        geometry.add_floor_friction(space, self.ball, p.ball_mu)
        robots = []
        for (x, y), force in (((ax, ay), p.robot_force), ((tx, ty), p.idle_force)):
            body, _ = geometry.dynamic_circle(space, (x, y), p.robot_radius, p.robot_mass, e, f)
            robots.append(geometry.add_drive(
                space, body, force, p.robot_torque, p.robot_turn_rate))
        self._drive, self._idle_drive = robots
        self.robot = self._drive.body  # the acting robot
        self.idle = self._idle_drive.body  # the robot standing still
        # live readings of the three positions (in place when the fast path is on)
        self._views = tuple(
            fastpath.position_view(b) for b in (self.robot, self.ball, self.idle))
        angle = fastpath.angle_view(self.robot)
        # The period: compiled where the world's rules are, every reading is in place and
        # Chipmunk's calls are at hand as C calls; else the same code interpreted, through
        # cffi. ``module`` (soccer_control or its reference) is the probe's choice.
        if module is None:
            module = world._impl
        calls = None
        if _is_compiled(module):
            calls = fastpath.compiled_calls(space, self._drive.control)
            if calls is None or not all(fastpath.is_fast(v) for v in (*self._views, angle)):
                module, calls = reference_module(), None
        if calls is None:
            calls = types.SimpleNamespace(step=self._settled), self._drive
        rules = (world.rules if module is world._impl else world.reference_rules()
                 if module is reference_module() else module.SoccerRules(p, world.control_period))
        self._period = module.SoccerPeriod(rules, self.substeps, self.dt, *self._views, angle,
                                           self._stepper, *calls)

    @staticmethod
    def _build_walls(space, p) -> list:
        L, W, t = p.field_length, p.field_width, p.wall_thickness
        x1 = L + p.goal_depth
        lo, hi = p.goal_low, p.goal_high
        return geometry.static_walls(space, boxes=(
            ((-t, -t), (x1 + t, 0.0)),  # bottom
            ((-t, W), (x1 + t, W + t)),  # top
            ((-t, 0.0), (0.0, W)),  # left
            ((L, 0.0), (x1 + t, lo)),  # right, below the mouth, and the box's lower side
            ((L, hi), (x1 + t, W)),  # right, above the mouth, and the box's upper side
            ((x1, lo), (x1 + t, hi)),  # back of the goal box
        ), elasticity=p.elasticity, friction=p.surface_friction)

    @property
    def time(self) -> float:
        """Seconds simulated so far."""
        return self._period.n * self.dt

    @property
    def compiled(self) -> bool:
        """Whether this episode's period runs compiled (``soccer_control`` built by Cython)."""
        return _is_compiled(type(self._period))

    def frame(self) -> Frame:
        """True positions now: the actor (``demonstrator``), ``ball``, the idle robot
        (``teammate``), each a float array of shape (2,)."""
        va, vb, vc = self._views  # copies of the live readings
        return {"demonstrator": np.array(va, dtype=float), "ball": np.array(vb, dtype=float),
                "teammate": np.array(vc, dtype=float)}

    def _person(self, command: Command) -> None:
        """A person's drive for the period: heading kept, speed capped."""
        k = min(1.0, self.world.params.robot_speed / (math.hypot(command.vx, command.vy) or 1.0))
        self._drive.command(command.vx * k, command.vy * k)

    def state(self) -> tuple[float, ...]:
        """The state variables now, the floats of ``world.state_vars(self.frame())`` as a
        tuple (read in place, no frame built)."""
        return self._period.state()

    def advance(self, action: int | Command | None, goal: int) -> bool:
        """``step(action, stop_on=goal)`` checking only behavior ``goal``'s predicate: the same
        physics, the same substep to stop at; returns whether that predicate held at a
        substep of the period (the other flags are not computed)."""
        if isinstance(action, Command):
            self._person(action)
            return self._period.run(goal)
        return self._period.advance(action, goal)

    def step(self, action: int | Command | None, stop_on: int | None = None) -> np.ndarray:
        """One control period (see ``repro.worlds.base.Episode.step``)."""
        if isinstance(action, Command):
            self._person(action)
            return _FLAGS[self._period.run_all(stop_on)].copy()
        return _FLAGS[self._period.step(action, stop_on)].copy()


_FLAGS = tuple(np.array([(k >> i) & 1 for i in range(len(BEHAVIORS))], dtype=bool)
               for k in range(1 << len(BEHAVIORS)))


# ---- which soccer_control runs --------------------------------------------------------------

def _is_compiled(obj) -> bool:
    """Whether ``obj`` (a module, or a class of one) is soccer_control compiled."""
    name = getattr(obj, "__module__", None) if isinstance(obj, type) else obj.__name__
    return name == soccer_control.__name__ and str(soccer_control.__file__).endswith(
        tuple(importlib.machinery.EXTENSION_SUFFIXES))


@functools.cache
def reference_module():
    """``soccer_control`` interpreted: the module itself where it is not compiled, else its
    source file loaded once more as plain Python (the reference the probe compares with)."""
    if not _is_compiled(soccer_control):
        return soccer_control
    path = Path(soccer_control.__file__).with_name("soccer_control.py")
    spec = importlib.util.spec_from_file_location("repro.worlds._soccer_control_reference", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def rules_module():
    """The ``soccer_control`` the worlds use: the compiled one where it is built, the fast
    paths are on and its probe passed (``probe_compiled``, once per process); else the
    reference. A failed probe warns once and the reference runs: the same results, slower."""
    if (_is_compiled(soccer_control) and fastpath.enabled()
            and fastpath.probe("compiled soccer period", probe_compiled)):
        return soccer_control
    return reference_module()


def _bodies(episode) -> tuple:
    """Every body's position, velocity, angle and spin (the robots, the ball, both control
    bodies), as plain floats."""
    bodies = (episode.robot, episode.ball, episode.idle, episode._drive.control,
              episode._idle_drive.control)
    return tuple((*b.position, *b.velocity, b.angle, b.angular_velocity) for b in bodies)


def probe_compiled() -> None:
    """The compiled ``soccer_control`` against its reference: whole episodes (8 seeded
    placements, both ball readings, both actors, 40 periods each of seeded actions and goals
    through ``advance`` and ``step``), every body the same double at every period, and every
    flag, stopping substep and state variable; then the controllers alone on 300 seeded scenes
    all over the field (the branches episodes seldom reach). Raises on any difference."""
    ref = reference_module()
    rng = np.random.default_rng(20261222)
    for reading in BALL_ACTIONS:
        world = SoccerWorld(SoccerParams(ball_actions=reading))
        for k in range(8):
            actor = ("learner", "other")[k % 2]
            place = world.random_placement(rng, actor)
            fast = SoccerEpisode(world, place, actor, module=soccer_control)
            slow = SoccerEpisode(world, place, actor, module=ref)
            for period in range(40):
                u = rng.random()
                action = None if u < 0.05 else int(rng.integers(len(ACTIONS)))
                goal = int(rng.integers(len(BEHAVIORS)))
                if rng.random() < 0.5:
                    got, want = fast.advance(action, goal), slow.advance(action, goal)
                else:
                    stop = None if rng.random() < 0.3 else goal
                    got, want = (tuple(e.step(action, stop)) for e in (fast, slow))
                if (got, fast.time, fast.state(), _bodies(fast)) != \
                        (want, slow.time, slow.state(), _bodies(slow)):
                    raise AssertionError(f"{reading}, placement {k}, period {period}: the "
                                         "compiled period differs from its reference")
        rules = soccer_control.SoccerRules(world.params, world.control_period)
        twin = ref.SoccerRules(world.params, world.control_period)
        p = world.params
        for _ in range(300):
            px, bx, tx = rng.uniform(-0.1, p.field_length + 0.1, 3)
            py, by, ty = rng.uniform(-0.1, p.field_width + 0.1, 3)
            if rng.random() < 0.3:  # the ball at the robot: the push and orbit branches
                bx, by = px + rng.normal(0, 0.15), py + rng.normal(0, 0.15)
            angle = rng.uniform(-7.0, 7.0)
            for a in range(len(ACTIONS)):
                scene = (a, px, py, bx, by, tx, ty, angle)
                if rules.command(*scene) != twin.command(*scene):
                    raise AssertionError(f"action {a} at {scene[1:7]}: the compiled "
                                         "controller differs from its reference")
