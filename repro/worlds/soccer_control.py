"""The soccer world's controllers: what velocity and heading each of the four actions
commands for the robot that acts, given the three positions at the start of a control
period (``SoccerWorld._control``), and the staging geometry the scripted expert and the
positioning reading share (``behind_ball``). Plain float arithmetic, no physics: a mixin of
``repro.worlds.soccer.SoccerWorld``, which supplies ``params``, the free box ``_free`` a robot
centre must keep to, the goal point ``_gx, _gy``, ``control_period`` and ``_position`` (the
positioning reading of the ball actions)."""

from __future__ import annotations

import dataclasses
import math

from repro.worlds import fastpath
from repro.worlds.base import Frame

try:  # built by the install where a C compiler is at hand (setup.py); else Python alone
    from repro.worlds import _soccer_period
except ImportError:  # pragma: no cover - the tests require the build
    _soccer_period = None

ACTIONS = ("to_goal", "to_teammate", "ball_to_goal", "ball_to_teammate")
TO_GOAL, TO_TEAMMATE, BALL_TO_GOAL, BALL_TO_TEAMMATE = range(4)


def wrap_angle(a: float) -> float:
    """Angle ``a`` wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def angle_between(ux: float, uy: float, vx: float, vy: float) -> float:
    """Absolute angle in [0, pi] between vectors u and v (0 when either is zero)."""
    return abs(math.atan2(ux * vy - uy * vx, ux * vx + uy * vy))


class SoccerControllers:
    """The four action controllers and their geometry (see the module docstring)."""

    def _push_direction(self, bx, by, tx, ty, px, py):
        """Unit direction to push the ball from (bx, by) toward (tx, ty), turned toward
        parallel with a wall where the staging point behind the ball would be outside."""
        p = self.params
        ux, uy = tx - bx, ty - by
        n = math.hypot(ux, uy)
        if n < 1e-9:  # ball on the target: push it the way the robot faces it
            ux, uy = bx - px, by - py
            n = math.hypot(ux, uy) or 1.0
        ux, uy = ux / n, uy / n
        reach = p.robot_radius + p.ball_radius + p.approach_gap
        x0, x1, y0, y1 = self._free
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
                uy = 1.0 if by < 0.5 * p.field_width else -1.0
        turned = False
        if by - uy * reach > y1:
            uy, turned = max(uy, min(0.0, (by - y1) / reach)), True
        elif by - uy * reach < y0:
            uy, turned = min(uy, max(0.0, (by - y0) / reach)), True
        if turned:
            if ux == 0.0:
                sx = 1.0 if bx < 0.5 * p.field_length else -1.0
            elif ux < 0.0:
                sx = -1.0
            ux = sx * math.sqrt(max(0.0, 1.0 - uy * uy))
        return ux, uy

    def _clear_of(self, bx, by, ux, uy, ox, oy):
        """Push direction (ux, uy) turned, by as little as will do, so that its staging point
        behind the ball is reachable: clear of the standing robot at (ox, oy) (a ball resting
        against it) and inside the field."""
        p = self.params
        reach = p.robot_radius + p.ball_radius + p.approach_gap
        need2 = (2.0 * p.robot_radius + p.wall_margin) ** 2

        def free(cx, cy):
            sx, sy = bx - cx * reach, by - cy * reach
            return (sx - ox) ** 2 + (sy - oy) ** 2 >= need2

        if free(ux, uy):
            return ux, uy
        for k in range(1, 13):  # up to 90 degrees either way, 7.5 degrees at a time
            for a in (0.1309 * k, -0.1309 * k):
                c, s_ = math.cos(a), math.sin(a)
                cx, cy = c * ux - s_ * uy, s_ * ux + c * uy
                if free(cx, cy) and self._inside(bx - cx * reach, by - cy * reach):
                    return cx, cy
        return ux, uy

    def _goto(self, px, py, qx, qy):
        """Velocity toward (qx, qy) at top speed, slowing so as to arrive within a period."""
        ex, ey = qx - px, qy - py
        d = math.hypot(ex, ey)
        if d < 1e-9:
            return 0.0, 0.0
        v = min(self.params.robot_speed, d / self.control_period)
        return ex / d * v, ey / d * v

    def _clamp(self, x, y):
        x0, x1, y0, y1 = self._free
        return min(max(x, x0), x1), min(max(y, y0), y1)

    def _avoid(self, px, py, vx, vy, ox, oy, qx, qy):
        """Velocity (vx, vy) turned, at the same speed, so as to pass the standing robot at
        (ox, oy) with a gap of ``avoid_gap`` instead of running into it on the way to the point
        (qx, qy); a smaller gap where that point itself is closer to it."""
        p = self.params
        speed = math.hypot(vx, vy)
        if speed < 1e-9:
            return vx, vy
        cx, cy = ox - px, oy - py
        d = math.hypot(cx, cy)
        target_d = math.hypot(qx - px, qy - py)
        contact = 2.0 * p.robot_radius
        clear = min(contact + p.avoid_gap, max(contact, math.hypot(qx - ox, qy - oy)))
        ahead = (cx * vx + cy * vy) / speed
        if ahead <= 0.0 or d > p.avoid_range + clear:
            return vx, vy
        lateral = (vx * cy - vy * cx) / speed  # > 0: the obstacle is left of the path
        if abs(lateral) >= clear or ahead - clear > target_d:
            return vx, vy
        # pass it on the side the path leans to, unless a wall closes that side
        side = -1.0 if lateral >= 0.0 else 1.0
        ux, uy = cx / d, cy / d
        if not self._inside(ox - side * uy * clear, oy + side * ux * clear):
            side = -side
        off = math.asin(min(1.0, clear / d))
        heading = math.atan2(cy, cx) + side * off
        return speed * math.cos(heading), speed * math.sin(heading)

    def _arc_free(self, bx, by, rho, phi, delta):
        """Whether the arc of radius ``rho`` round (bx, by) from angle ``phi`` turning by
        ``delta`` stays where a robot centre can be (sampled every 0.25 rad)."""
        # A sample's x is fl(bx + fl(rho cos a)), and IEEE rounding is monotone, so every sample
        # lies within [fl(bx - r), fl(bx + r)] for any r >= rho |cos a| (likewise y): where the
        # circle's extent in x (or y) is inside the free box, no sample can leave it that way,
        # and that coordinate is not computed. The same answer as testing every sample whole;
        # the margin on rho only covers a libm whose cos or sin strays a few ulps past 1.
        r = rho * 1.000001
        x0, x1, y0, y1 = self._free
        check_x = not (x0 <= bx - r and bx + r <= x1)
        check_y = not (y0 <= by - r and by + r <= y1)
        if not (check_x or check_y):
            return True
        k = max(1, int(abs(delta) / 0.25))
        cos, sin = math.cos, math.sin
        for i in range(1, k + 1):
            a = phi + delta * i / k
            if check_x and not x0 <= bx + rho * cos(a) <= x1:
                return False
            if check_y and not y0 <= by + rho * sin(a) <= y1:
                return False
        return True

    def _inside(self, x, y):
        x0, x1, y0, y1 = self._free
        return x0 <= x <= x1 and y0 <= y <= y1

    def _via(self, bx, by, tx, ty, ox, oy):
        """Where to push the ball from b toward t when the standing robot at o is in the way:
        a point beside o (on the side the ball's line passes, unless a wall closes it), else
        t itself."""
        p = self.params
        lx, ly = tx - bx, ty - by
        n = math.hypot(lx, ly)
        if n < 1e-9:
            return tx, ty
        lx, ly = lx / n, ly / n
        cx, cy = ox - bx, oy - by
        along = cx * lx + cy * ly
        lateral = lx * cy - ly * cx  # > 0: the robot is left of the ball's line
        contact = p.robot_radius + p.ball_radius
        if along <= 0.0 or along >= n or abs(lateral) >= contact + p.avoid_gap:
            return tx, ty
        side = -1.0 if lateral >= 0.0 else 1.0
        off = contact + 2.0 * p.avoid_gap
        vx, vy = ox - side * ly * off, oy + side * lx * off
        x0, x1, y0, y1 = self._free
        r = p.ball_radius + p.wall_margin
        if not (r <= vx <= p.field_length - r and r <= vy <= p.field_width - r):
            vx, vy = ox + side * ly * off, oy - side * lx * off
        return vx, vy

    def behind_ball(self, frame: Frame, target: str) -> bool:
        """Whether the actor of ``frame`` stands behind the ball for moving it to ``target``
        (``"goal"`` or ``"teammate"``): within ``push_tolerance`` of the line from the staging
        point through the ball and no farther than ``orbit_gap`` beyond the staging point,
        where the ball controllers push (``push``) or hold (``position``)."""
        px, py = (float(v) for v in frame["demonstrator"])
        bx, by = (float(v) for v in frame["ball"])
        ox, oy = (float(v) for v in frame["teammate"])
        if target == "goal":
            gx, gy = self._via(bx, by, *self.params.shoot_target, ox, oy)
        elif target == "teammate":
            gx, gy = ox, oy
        else:
            raise ValueError(f"target must be 'goal' or 'teammate', got {target!r}")
        p = self.params
        ux, uy = self._push_direction(bx, by, gx, gy, px, py)
        ux, uy = self._clear_of(bx, by, ux, uy, ox, oy)
        wx, wy = px - bx, py - by
        delta = wrap_angle(math.atan2(-uy, -ux) - math.atan2(wy, wx))
        reach = p.robot_radius + p.ball_radius + p.approach_gap
        return abs(delta) <= p.push_tolerance and math.hypot(wx, wy) <= reach + p.orbit_gap

    def _push(self, px, py, bx, by, tx, ty, ox, oy):
        """Velocity of the ball controller: robot at p, ball at b, target t, the standing
        robot at o (avoided on the way behind the ball, not while pushing). Under
        ``ball_actions="position"`` the robot behind the ball drives to the staging point and
        stands there instead of pushing."""
        p = self.params
        ux, uy = self._push_direction(bx, by, tx, ty, px, py)
        ux, uy = self._clear_of(bx, by, ux, uy, ox, oy)
        contact = p.robot_radius + p.ball_radius
        reach = contact + p.approach_gap
        wx, wy = px - bx, py - by
        dist = math.hypot(wx, wy)
        delta = wrap_angle(math.atan2(-uy, -ux) - math.atan2(wy, wx))
        if self._position and abs(delta) <= p.push_tolerance and dist <= reach + p.orbit_gap:
            # behind the ball: settle on the staging point (never nearer the ball than it)
            qx, qy = self._clamp(bx - ux * reach, by - uy * reach)
            return self._goto(px, py, qx, qy)
        if abs(delta) <= p.push_tolerance and dist <= reach + p.orbit_gap:
            # behind the ball: push along u, steering back onto the line behind it
            nx, ny = -uy, ux
            lateral = wx * nx + wy * ny
            vx = p.robot_speed * ux - p.lateral_gain * lateral * nx
            vy = p.robot_speed * uy - p.lateral_gain * lateral * ny
            s = math.hypot(vx, vy)
            if s > p.robot_speed:
                vx, vy = vx / s * p.robot_speed, vy / s * p.robot_speed
            return vx, vy
        rho = contact + p.orbit_gap
        if dist > rho and abs(delta) <= math.acos(min(1.0, rho / dist)) + p.push_tolerance:
            # the straight way to the staging point passes clear of the ball
            qx, qy = self._clamp(bx - ux * reach, by - uy * reach)
            vx, vy = self._goto(px, py, qx, qy)
            return self._avoid(px, py, vx, vy, ox, oy, qx, qy)
        # circle round the ball, on the shorter side unless a wall closes its arc
        side = 1.0 if delta >= 0.0 else -1.0
        phi = math.atan2(wy, wx)
        if not self._arc_free(bx, by, rho, phi, delta):
            other = delta - 2.0 * math.pi * side
            if self._arc_free(bx, by, rho, phi, other):
                side, delta = -side, other
        if dist > rho:
            phi += side * math.acos(rho / dist)  # tangent point of the orbit circle
        phi += side * min(abs(delta), 0.8)
        qx, qy = self._clamp(bx + rho * math.cos(phi), by + rho * math.sin(phi))
        ex, ey = qx - px, qy - py
        d = math.hypot(ex, ey)
        if d < 1e-9:
            return 0.0, 0.0
        vx, vy = ex / d * p.robot_speed, ey / d * p.robot_speed
        return self._avoid(px, py, vx, vy, ox, oy, qx, qy)

    def _control(self, action, px, py, bx, by, tx, ty):
        """``(vx, vy, heading)`` of controller ``action`` for the actor at p."""
        if action == TO_GOAL:
            vx, vy = self._goto(px, py, self._gx, self._gy)
            vx, vy = self._avoid(px, py, vx, vy, tx, ty, self._gx, self._gy)
            return vx, vy, math.atan2(self._gy - py, self._gx - px)
        if action == TO_TEAMMATE:
            vx, vy = self._goto(px, py, tx, ty)
            return vx, vy, math.atan2(ty - py, tx - px)
        if action == BALL_TO_GOAL:
            hx, hy = self.params.shoot_target
            gx, gy = self._via(bx, by, hx, hy, tx, ty)
        elif action == BALL_TO_TEAMMATE:
            gx, gy = hx, hy = tx, ty
        else:
            raise ValueError(f"no action {action!r} in soccer (0..{len(ACTIONS) - 1} or None)")
        vx, vy = self._push(px, py, bx, by, gx, gy, tx, ty)
        return vx, vy, math.atan2(hy - py, hx - px)


# ---- the same period in C ------------------------------------------------------------------

def period_constants(world) -> tuple[float, ...]:
    """The numbers ``repro/worlds/_soccer_period.c`` reads, in its ``C_*`` order: the
    parameters the controllers use, the goal point, the free box, the goal box, the squared
    goal distances and the substep length (m, m/s, s, rad)."""
    p = world.params
    numbers = (p.robot_radius, p.ball_radius, p.approach_gap, p.wall_margin, p.field_length,
               p.field_width, p.robot_speed, world.control_period, p.avoid_gap, p.avoid_range,
               p.push_tolerance, p.orbit_gap, p.lateral_gain, *p.shoot_target, world._gx,
               world._gy, *world._free, *world._box, world._ball_d2, world._goal_d2,
               world._mate_d2, world._pass_d2, world.dt)
    return tuple(float(v) for v in numbers)


def compiled_controllers(world):
    """The C controllers of ``world`` alone (``.control(action, px, py, bx, by, tx, ty,
    angle) -> (vx, vy, commanded angle)``, no episode), or None where the module is not
    built."""
    if _soccer_period is None:
        return None
    return _soccer_period.Period(period_constants(world), world.substeps, world._position,
                                 (0,) * 8, 0, 0, None)


def _probe_compiled(world) -> None:
    """The C controllers against the Python ones (the reference) on 300 seeded random
    scenes all over the field, every action, both ball readings: the same doubles, or the
    compiled period is not used (a compiler that fused or reordered float operations, say)."""
    import numpy as np

    rng = np.random.default_rng(20261217)
    p = world.params
    for position in (False, True):
        twin = type(world)(dataclasses.replace(
            p, ball_actions="position" if position else "push"))
        c = compiled_controllers(twin)
        for _ in range(300):
            px, bx, tx = rng.uniform(-0.1, p.field_length + 0.1, 3)
            py, by, ty = rng.uniform(-0.1, p.field_width + 0.1, 3)
            if rng.random() < 0.3:  # the ball at the robot: the push and orbit branches
                bx, by = px + rng.normal(0, 0.15), py + rng.normal(0, 0.15)
            angle = rng.uniform(-7.0, 7.0)
            for a in range(len(ACTIONS)):
                vx, vy, heading = twin._control(a, px, py, bx, by, tx, ty)
                want = (vx, vy, angle + wrap_angle(heading - angle))
                got = c.control(a, px, py, bx, by, tx, ty, angle)
                if got != want:
                    raise AssertionError(f"action {a} at {(px, py, bx, by, tx, ty)}: C gives "
                                         f"{got}, Python {want}")


def compiled_period(world, space, robot, ball, idle, control):
    """The C period of one soccer episode (``command(action)``, ``advance(action, goal) ->
    (hit, substeps)``, ``state()``: ``SoccerEpisode``'s, the same doubles) driving ``space``:
    the acting ``robot``, the ``ball``, the ``idle`` robot and the acting drive's kinematic
    ``control`` body. None where the module is not built, a fast path it stands on is off,
    or its probe failed: the episode then runs its Python code."""
    if _soccer_period is None or not fastpath.probe("compiled soccer period",
                                                    lambda: _probe_compiled(world)):
        return None
    h = fastpath.chipmunk_handles(space, (robot, ball, idle, control))
    if h is None:
        return None
    return _soccer_period.Period(period_constants(world), world.substeps, world._position,
                                 (h.space, *h.bodies, h.step, h.set_velocity, h.set_angle),
                                 h.position_offset, h.angle_offset,
                                 (space, robot, ball, idle, control))
