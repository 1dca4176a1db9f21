"""The soccer world's rules, written once: what velocity and heading each of the four actions
commands (``SoccerRules.control``), the staging geometry the expert and the positioning
reading share (``behind_ball``), the five goal predicates (``SoccerRules.holds``), the state
variables (``SoccerRules.state``), and one episode's control period (``SoccerPeriod``: the
drive command, the substep loop with its goal checks, the state now).

One source, two ways to run it. This file is plain Python and is the reference. Where Cython
is at hand the install also compiles this very file (``setup.py``; the C types are in
``soccer_control.pxd`` beside it, nothing else), and ``repro.worlds.soccer`` uses the compiled
module only after ``probe`` has run whole episodes through both and found every body the
same at every period (``soccer.rules_module``). Float operations are Python's in either: the
same operations in the same order, compiled without fused multiply-add; ``math.hypot`` is
called through Python (``_hypot``) because CPython computes it with its own algorithm, not
the C library's; ``%`` and ``min``/``max`` keep Python's semantics under Cython's defaults.

Units: metres, seconds, radians, m/s."""

from __future__ import annotations

import math
from math import hypot as _hypot  # CPython's, in the compiled module too (see above)

ACTIONS = ("to_goal", "to_teammate", "ball_to_goal", "ball_to_teammate")
TO_GOAL, TO_TEAMMATE, BALL_TO_GOAL, BALL_TO_TEAMMATE = range(4)
# goal predicates, in the world's behaviors order (bit i of a flags int is behavior i)
APPROACH_BALL, APPROACH_GOAL, APPROACH_TEAMMATE, SHOOT, PASS = range(5)
N_GOALS = 5
# the same numbers as C integers in the compiled module (plain globals here)
_TO_GOAL, _TO_TEAMMATE, _BALL_TO_GOAL = TO_GOAL, TO_TEAMMATE, BALL_TO_GOAL
_APPROACH_BALL, _APPROACH_GOAL, _APPROACH_TEAMMATE, _SHOOT = (
    APPROACH_BALL, APPROACH_GOAL, APPROACH_TEAMMATE, SHOOT)
_N_GOALS = N_GOALS

_PI = 3.141592653589793  # math.pi (a literal: the compiled module's math is libm's)
_TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """Angle ``a`` wrapped to [-pi, pi)."""
    return (a + _PI) % _TWO_PI - _PI


def angle_between(ux: float, uy: float, vx: float, vy: float) -> float:
    """Absolute angle in [0, pi] between vectors u and v (0 when either is zero)."""
    return abs(math.atan2(ux * vy - uy * vx, ux * vx + uy * vy))


def _check_action(action) -> int:
    if action < 0 or action >= 4:
        raise ValueError(f"no action {action!r} in soccer (0..3 or None)")
    return 0


def _check_goal(goal) -> int:
    if goal < 0 or goal >= _N_GOALS:
        raise ValueError(f"no goal {goal!r} in soccer (0..{_N_GOALS - 1})")
    return 0


class SoccerRules:
    """The controllers, goal predicates and state variables of one ``SoccerParams``: plain
    float arithmetic on positions, no physics. ``free`` is the box a robot centre keeps to
    ``(x0, x1, y0, y1)``, ``box`` the goal box, ``goal`` the goal point; ``ball_d2``,
    ``goal_d2``, ``mate_d2``, ``pass_d2`` the distance goals as squared centre distances."""

    def __init__(self, params, control_period: float):
        p = params
        self.params = p
        self.control_period = float(control_period)
        self.robot_radius, self.ball_radius = float(p.robot_radius), float(p.ball_radius)
        self.approach_gap, self.wall_margin = float(p.approach_gap), float(p.wall_margin)
        self.field_length, self.field_width = float(p.field_length), float(p.field_width)
        self.robot_speed, self.avoid_gap = float(p.robot_speed), float(p.avoid_gap)
        self.avoid_range, self.push_tolerance = float(p.avoid_range), float(p.push_tolerance)
        self.orbit_gap, self.lateral_gain = float(p.orbit_gap), float(p.lateral_gain)
        self.shoot_x, self.shoot_y = (float(v) for v in p.shoot_target)
        self.gx, self.gy = (float(v) for v in p.goal_point)
        self.goal = (self.gx, self.gy)
        rr, rb = self.robot_radius, self.ball_radius
        self.ball_d2 = (rr + rb + p.ball_gap) ** 2
        self.goal_d2 = p.goal_radius**2
        self.mate_d2 = (2.0 * rr + p.teammate_gap) ** 2
        self.pass_d2 = (rr + rb + p.pass_gap) ** 2
        self.bx0, self.bx1 = self.field_length, self.field_length + p.goal_depth
        self.by0, self.by1 = float(p.goal_low), float(p.goal_high)
        self.box = (self.bx0, self.bx1, self.by0, self.by1)
        m = rr + p.wall_margin
        self.x0, self.x1, self.y0, self.y1 = m, self.field_length - m, m, self.field_width - m
        self.free = (self.x0, self.x1, self.y0, self.y1)
        self.position = p.ball_actions == "position"

    def __reduce__(self):
        return type(self), (self.params, self.control_period)

    # ---- goal predicates and state variables ------------------------------------------------

    def holds(self, goal, px, py, bx, by, tx, ty):
        """Whether behavior ``goal``'s predicate holds for the actor at p, ball b, the other
        robot at t."""
        if goal == _SHOOT:
            return self.bx0 < bx <= self.bx1 and self.by0 <= by <= self.by1
        if goal == _APPROACH_BALL:
            ex, ey, d2 = bx - px, by - py, self.ball_d2
        elif goal == _APPROACH_GOAL:
            ex, ey, d2 = self.gx - px, self.gy - py, self.goal_d2
        elif goal == _APPROACH_TEAMMATE:
            ex, ey, d2 = tx - px, ty - py, self.mate_d2
        else:
            ex, ey, d2 = tx - bx, ty - by, self.pass_d2
        return ex * ex + ey * ey <= d2

    def flags(self, px, py, bx, by, tx, ty):
        """Every goal predicate as bits of one int (bit i: behavior i holds)."""
        f = 0
        for goal in range(_N_GOALS):
            if self.holds(goal, px, py, bx, by, tx, ty):
                f |= 1 << goal
        return f

    def state(self, dx, dy, bx, by, tx, ty):
        """``(d_b, d_g, d_r, theta_bg, theta_br)`` from the actor at d."""
        ubx, uby = bx - dx, by - dy
        ugx, ugy = self.gx - dx, self.gy - dy
        utx, uty = tx - dx, ty - dy
        return (_hypot(ubx, uby), _hypot(ugx, ugy), _hypot(utx, uty),
                angle_between(ubx, uby, ugx, ugy), angle_between(ubx, uby, utx, uty))

    # ---- the controllers --------------------------------------------------------------------

    def push_direction(self, bx, by, tx, ty, px, py):
        """Unit direction to push the ball from (bx, by) toward (tx, ty), turned toward
        parallel with a wall where the staging point behind the ball would be outside."""
        ux, uy = tx - bx, ty - by
        n = _hypot(ux, uy)
        if n < 1e-9:  # ball on the target: push it the way the robot faces it
            ux, uy = bx - px, by - py
            n = _hypot(ux, uy)
            if n == 0.0:
                n = 1.0
        ux, uy = ux / n, uy / n
        reach = self.robot_radius + self.ball_radius + self.approach_gap
        x0, x1, y0, y1 = self.x0, self.x1, self.y0, self.y1
        sx = 1.0 if ux >= 0.0 else -1.0
        sy = 1.0 if uy >= 0.0 else -1.0
        # staging point s = b - u * reach must satisfy x0 <= s_x <= x1 and y0 <= s_y <= y1
        turned = False
        if bx - ux * reach > x1:  # need u_x >= (bx - x1)/reach; at most parallel (0)
            ux, turned = max(ux, min(0.0, (bx - x1) / reach)), True
        elif bx - ux * reach < x0:
            ux, turned = min(ux, max(0.0, (bx - x0) / reach)), True
        if turned:
            uy = sy * math.sqrt(max(0.0, 1.0 - ux * ux))
            if uy == 0.0 and ux == 0.0:
                uy = 1.0 if by < 0.5 * self.field_width else -1.0
        turned = False
        if by - uy * reach > y1:
            uy, turned = max(uy, min(0.0, (by - y1) / reach)), True
        elif by - uy * reach < y0:
            uy, turned = min(uy, max(0.0, (by - y0) / reach)), True
        if turned:
            if ux == 0.0:
                sx = 1.0 if bx < 0.5 * self.field_length else -1.0
            elif ux < 0.0:
                sx = -1.0
            ux = sx * math.sqrt(max(0.0, 1.0 - uy * uy))
        return ux, uy

    def _staging_free(self, bx, by, cx, cy, ox, oy):
        """Whether the staging point behind the ball for push direction c is clear of the
        standing robot at o."""
        reach = self.robot_radius + self.ball_radius + self.approach_gap
        need2 = (2.0 * self.robot_radius + self.wall_margin) ** 2
        sx, sy = bx - cx * reach, by - cy * reach
        return (sx - ox) ** 2 + (sy - oy) ** 2 >= need2

    def clear_of(self, bx, by, ux, uy, ox, oy):
        """Push direction (ux, uy) turned, by as little as will do, so that its staging point
        behind the ball is reachable: clear of the standing robot at (ox, oy) (a ball resting
        against it) and inside the field."""
        if self._staging_free(bx, by, ux, uy, ox, oy):
            return ux, uy
        reach = self.robot_radius + self.ball_radius + self.approach_gap
        for k in range(1, 13):  # up to 90 degrees either way, 7.5 degrees at a time
            for j in range(2):
                a = 0.1309 * k if j == 0 else -0.1309 * k
                c, s_ = math.cos(a), math.sin(a)
                cx, cy = c * ux - s_ * uy, s_ * ux + c * uy
                if (self._staging_free(bx, by, cx, cy, ox, oy)
                        and self.inside(bx - cx * reach, by - cy * reach)):
                    return cx, cy
        return ux, uy

    def _goto(self, px, py, qx, qy):
        """Velocity toward (qx, qy) at top speed, slowing so as to arrive within a period."""
        ex, ey = qx - px, qy - py
        d = _hypot(ex, ey)
        if d < 1e-9:
            return 0.0, 0.0
        v = min(self.robot_speed, d / self.control_period)
        return ex / d * v, ey / d * v

    def _clamp(self, x, y):
        return min(max(x, self.x0), self.x1), min(max(y, self.y0), self.y1)

    def _avoid(self, px, py, vx, vy, ox, oy, qx, qy):
        """Velocity (vx, vy) turned, at the same speed, so as to pass the standing robot at
        (ox, oy) with a gap of ``avoid_gap`` instead of running into it on the way to the point
        (qx, qy); a smaller gap where that point itself is closer to it."""
        speed = _hypot(vx, vy)
        if speed < 1e-9:
            return vx, vy
        cx, cy = ox - px, oy - py
        d = _hypot(cx, cy)
        target_d = _hypot(qx - px, qy - py)
        contact = 2.0 * self.robot_radius
        clear = min(contact + self.avoid_gap, max(contact, _hypot(qx - ox, qy - oy)))
        ahead = (cx * vx + cy * vy) / speed
        if ahead <= 0.0 or d > self.avoid_range + clear:
            return vx, vy
        lateral = (vx * cy - vy * cx) / speed  # > 0: the obstacle is left of the path
        if abs(lateral) >= clear or ahead - clear > target_d:
            return vx, vy
        # pass it on the side the path leans to, unless a wall closes that side
        side = -1.0 if lateral >= 0.0 else 1.0
        ux, uy = cx / d, cy / d
        if not self.inside(ox - side * uy * clear, oy + side * ux * clear):
            side = -side
        off = math.asin(min(1.0, clear / d))
        heading = math.atan2(cy, cx) + side * off
        return speed * math.cos(heading), speed * math.sin(heading)

    def arc_free(self, bx, by, rho, phi, delta):
        """Whether the arc of radius ``rho`` round (bx, by) from angle ``phi`` turning by
        ``delta`` stays where a robot centre can be (sampled every 0.25 rad)."""
        # A sample's x is fl(bx + fl(rho cos a)), and IEEE rounding is monotone, so every sample
        # lies within [fl(bx - r), fl(bx + r)] for any r >= rho |cos a| (likewise y): where the
        # circle's extent in x (or y) is inside the free box, no sample can leave it that way,
        # and that coordinate is not computed. The same answer as testing every sample whole;
        # the margin on rho only covers a libm whose cos or sin strays a few ulps past 1.
        r = rho * 1.000001
        x0, x1, y0, y1 = self.x0, self.x1, self.y0, self.y1
        check_x = not (x0 <= bx - r and bx + r <= x1)
        check_y = not (y0 <= by - r and by + r <= y1)
        if not (check_x or check_y):
            return True
        k = int(abs(delta) / 0.25)
        if k < 1:
            k = 1
        for i in range(1, k + 1):
            a = phi + delta * i / k
            if check_x and not x0 <= bx + rho * math.cos(a) <= x1:
                return False
            if check_y and not y0 <= by + rho * math.sin(a) <= y1:
                return False
        return True

    def inside(self, x, y):
        """Whether (x, y) is where a robot centre can be (the free box)."""
        return self.x0 <= x <= self.x1 and self.y0 <= y <= self.y1

    def via(self, bx, by, tx, ty, ox, oy):
        """Where to push the ball from b toward t when the standing robot at o is in the way:
        a point beside o (on the side the ball's line passes, unless a wall closes it), else
        t itself."""
        lx, ly = tx - bx, ty - by
        n = _hypot(lx, ly)
        if n < 1e-9:
            return tx, ty
        lx, ly = lx / n, ly / n
        cx, cy = ox - bx, oy - by
        along = cx * lx + cy * ly
        lateral = lx * cy - ly * cx  # > 0: the robot is left of the ball's line
        contact = self.robot_radius + self.ball_radius
        if along <= 0.0 or along >= n or abs(lateral) >= contact + self.avoid_gap:
            return tx, ty
        side = -1.0 if lateral >= 0.0 else 1.0
        off = contact + 2.0 * self.avoid_gap
        vx, vy = ox - side * ly * off, oy + side * lx * off
        r = self.ball_radius + self.wall_margin
        if not (r <= vx <= self.field_length - r and r <= vy <= self.field_width - r):
            vx, vy = ox + side * ly * off, oy - side * lx * off
        return vx, vy

    def behind(self, px, py, bx, by, ox, oy, to_goal):
        """Whether the actor at p stands behind the ball b for moving it to the goal
        (``to_goal``) or to the other robot at o: within ``push_tolerance`` of the line from
        the staging point through the ball and no farther than ``orbit_gap`` beyond the
        staging point, where the ball controllers push (``push``) or hold (``position``)."""
        if to_goal:
            gx, gy = self.via(bx, by, self.shoot_x, self.shoot_y, ox, oy)
        else:
            gx, gy = ox, oy
        ux, uy = self.push_direction(bx, by, gx, gy, px, py)
        ux, uy = self.clear_of(bx, by, ux, uy, ox, oy)
        wx, wy = px - bx, py - by
        delta = wrap_angle(math.atan2(-uy, -ux) - math.atan2(wy, wx))
        reach = self.robot_radius + self.ball_radius + self.approach_gap
        return abs(delta) <= self.push_tolerance and _hypot(wx, wy) <= reach + self.orbit_gap

    def _push(self, px, py, bx, by, tx, ty, ox, oy):
        """Velocity of the ball controller: robot at p, ball at b, target t, the standing
        robot at o (avoided on the way behind the ball, not while pushing). Under
        ``ball_actions="position"`` the robot behind the ball drives to the staging point and
        stands there instead of pushing."""
        ux, uy = self.push_direction(bx, by, tx, ty, px, py)
        ux, uy = self.clear_of(bx, by, ux, uy, ox, oy)
        contact = self.robot_radius + self.ball_radius
        reach = contact + self.approach_gap
        wx, wy = px - bx, py - by
        dist = _hypot(wx, wy)
        delta = wrap_angle(math.atan2(-uy, -ux) - math.atan2(wy, wx))
        tol, speed = self.push_tolerance, self.robot_speed
        if self.position and abs(delta) <= tol and dist <= reach + self.orbit_gap:
            # behind the ball: settle on the staging point (never nearer the ball than it)
            qx, qy = self._clamp(bx - ux * reach, by - uy * reach)
            return self._goto(px, py, qx, qy)
        if abs(delta) <= tol and dist <= reach + self.orbit_gap:
            # behind the ball: push along u, steering back onto the line behind it
            nx, ny = -uy, ux
            lateral = wx * nx + wy * ny
            vx = speed * ux - self.lateral_gain * lateral * nx
            vy = speed * uy - self.lateral_gain * lateral * ny
            s = _hypot(vx, vy)
            if s > speed:
                vx, vy = vx / s * speed, vy / s * speed
            return vx, vy
        rho = contact + self.orbit_gap
        if dist > rho and abs(delta) <= math.acos(min(1.0, rho / dist)) + tol:
            # the straight way to the staging point passes clear of the ball
            qx, qy = self._clamp(bx - ux * reach, by - uy * reach)
            vx, vy = self._goto(px, py, qx, qy)
            return self._avoid(px, py, vx, vy, ox, oy, qx, qy)
        # circle round the ball, on the shorter side unless a wall closes its arc
        side = 1.0 if delta >= 0.0 else -1.0
        phi = math.atan2(wy, wx)
        if not self.arc_free(bx, by, rho, phi, delta):
            other = delta - _TWO_PI * side
            if self.arc_free(bx, by, rho, phi, other):
                side, delta = -side, other
        if dist > rho:
            phi += side * math.acos(rho / dist)  # tangent point of the orbit circle
        phi += side * min(abs(delta), 0.8)
        qx, qy = self._clamp(bx + rho * math.cos(phi), by + rho * math.sin(phi))
        ex, ey = qx - px, qy - py
        d = _hypot(ex, ey)
        if d < 1e-9:
            return 0.0, 0.0
        vx, vy = ex / d * speed, ey / d * speed
        return self._avoid(px, py, vx, vy, ox, oy, qx, qy)

    def control(self, action, px, py, bx, by, tx, ty):
        """``(vx, vy, heading)`` of controller ``action`` (0..3) for the actor at p, ball b,
        the other robot at t."""
        _check_action(action)
        if action == _TO_GOAL:
            vx, vy = self._goto(px, py, self.gx, self.gy)
            vx, vy = self._avoid(px, py, vx, vy, tx, ty, self.gx, self.gy)
            return vx, vy, math.atan2(self.gy - py, self.gx - px)
        if action == _TO_TEAMMATE:
            vx, vy = self._goto(px, py, tx, ty)
            return vx, vy, math.atan2(ty - py, tx - px)
        if action == _BALL_TO_GOAL:
            hx, hy = self.shoot_x, self.shoot_y
            gx, gy = self.via(bx, by, hx, hy, tx, ty)
        else:
            gx, gy = hx, hy = tx, ty
        vx, vy = self._push(px, py, bx, by, gx, gy, tx, ty)
        return vx, vy, math.atan2(hy - py, hx - px)

    def command(self, action, px, py, bx, by, tx, ty, angle):
        """``(vx, vy, commanded angle)``: ``control``, with the commanded angle kept near the
        body's ``angle`` now (the gear turns the shorter way)."""
        vx, vy, heading = self.control(action, px, py, bx, by, tx, ty)
        return vx, vy, angle + wrap_angle(heading - angle)


class SoccerPeriod:
    """One soccer episode's control period: the drive command from the positions at its
    start, then the physics substeps with the goal checks. ``robot``, ``ball``, ``idle``:
    live readings of the three positions (two doubles each, ``fastpath.position_view``);
    ``angle``: of the acting robot's angle (``fastpath.angle_view``); ``first_step(dt)``:
    the space's step for its first period (``fastpath.stepper``), ``settled.step(dt)`` after
    it (``fastpath.space_step``); ``drive.command(vx, vy, angle=None)``: the acting robot's
    drive (``fastpath.control_drive``). ``n`` is the substeps run so far."""

    def __init__(self, rules, substeps, dt, robot, ball, idle, angle, first_step, settled,
                 drive):
        self.rules = rules
        self.substeps, self.dt = int(substeps), float(dt)
        self.robot, self.ball, self.idle, self.angle = robot, ball, idle, angle
        self.first_step, self.settled, self.drive = first_step, settled, drive
        self.n = 0

    def command(self, action):
        """Set the acting drive for one period of ``action`` (0..3, its controller from the
        positions now; None: hold still)."""
        if action is None:
            self.drive.command(0.0, 0.0)
            return
        vx, vy, angle = self.rules.command(
            action, self.robot[0], self.robot[1], self.ball[0], self.ball[1], self.idle[0],
            self.idle[1], self.angle[0])
        self.drive.command(vx, vy, angle)

    def _substep(self):
        if self.n:
            self.settled.step(self.dt)
        else:  # pymunk adds the bodies on the first step
            self.first_step(self.dt)

    def run(self, goal):
        """The period's substeps, stopping after the one where behavior ``goal``'s predicate
        holds; returns whether it held (the other predicates are not computed)."""
        _check_goal(goal)
        rules = self.rules
        hit = False
        k = 0
        for k in range(1, self.substeps + 1):  # noqa: B007 - k is the substeps run
            self._substep()
            if rules.holds(goal, self.robot[0], self.robot[1], self.ball[0], self.ball[1],
                           self.idle[0], self.idle[1]):
                hit = True
                break
        self.n += k
        return hit

    def run_all(self, stop_on):
        """The period's substeps with every predicate checked at every substep; returns the
        bits that held at some substep (bit i: behavior i), stopping after the substep where
        ``stop_on``'s holds (None: never)."""
        stop_bit = 0
        if stop_on is not None:
            goal = stop_on
            _check_goal(goal)
            stop_bit = 1 << goal
        rules = self.rules
        flags = 0
        k = 0
        for k in range(1, self.substeps + 1):  # noqa: B007 - k is the substeps run
            self._substep()
            f = rules.flags(self.robot[0], self.robot[1], self.ball[0], self.ball[1],
                            self.idle[0], self.idle[1])
            flags |= f
            if f & stop_bit:
                break
        self.n += k
        return flags

    def advance(self, action, goal):
        """``command(action)``, then ``run(goal)``."""
        self.command(action)
        return self.run(goal)

    def step(self, action, stop_on):
        """``command(action)``, then ``run_all(stop_on)``."""
        self.command(action)
        return self.run_all(stop_on)

    def state(self):
        """``SoccerRules.state`` of the positions now."""
        return self.rules.state(self.robot[0], self.robot[1], self.ball[0], self.ball[1],
                                self.idle[0], self.idle[1])
