"""The tabletop world's plain float geometry: distances to the axis-aligned boxes, the goal
areas, and the palm's detour round the other box. Pure functions of floats (metres), no
numpy and no physics: they run inside every rollout."""

from __future__ import annotations

import math


def box_dist(px: float, py: float, bx: float, by: float, h: float) -> float:
    """Distance from (px, py) to the nearest point of the axis-aligned square of half-side
    ``h`` centred at (bx, by); 0 inside."""
    dx = abs(px - bx) - h
    dy = abs(py - by) - h
    if dx <= 0.0:
        return dy if dy > 0.0 else 0.0
    if dy <= 0.0:
        return dx
    return math.hypot(dx, dy)


def in_area(x, y, area, half) -> bool:
    """Whether (x, y) lies in the axis-aligned square of half-side ``half`` centred at
    ``area`` (edges included): the goal predicate of a box centre and an area."""
    ax, ay = area
    return abs(x - ax) <= half and abs(y - ay) <= half


def in_areas(rx, ry, bx, by, areas, ha) -> tuple[bool, bool, bool, bool]:
    """The four goal predicates: red box centre (rx, ry) in the magenta, then the cyan area,
    then the blue box (bx, by) in each; ``areas`` the two area centres, ``ha`` their
    half-side."""
    magenta, cyan = areas
    return (in_area(rx, ry, magenta, ha), in_area(rx, ry, cyan, ha),
            in_area(bx, by, magenta, ha), in_area(bx, by, cyan, ha))


def hits(px, py, gx, gy, ox, oy, e) -> bool:
    """Whether segment (px,py)-(gx,gy) crosses the open square of half-side ``e`` at (ox,oy)
    (Liang-Barsky clipping)."""
    dx, dy = gx - px, gy - py
    t0, t1 = 0.0, 1.0
    for q, s in (
        (-dx, px - (ox - e)),
        (dx, (ox + e) - px),
        (-dy, py - (oy - e)),
        (dy, (oy + e) - py),
    ):
        if q == 0.0:
            if s <= 0.0:
                return False
        else:
            t = s / q
            if q < 0.0:
                if t > t0:
                    t0 = t
            elif t < t1:
                t1 = t
            if t0 >= t1:
                return False
    return True


def detour(px, py, gx, gy, ox, oy, e):
    """The shortest path from p to g around the square of half-side ``e`` at (ox, oy): via one
    corner or two adjacent ones. A list of points (p first, g last), or ``None``.

    A segment ending at a corner crosses the square's interior exactly when its other end lies
    strictly inside the quadrant that opens from that corner over the square."""
    corners = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))  # counter-clockwise
    pts = [(ox + sx * e, oy + sy * e) for sx, sy in corners]
    from_p = [
        not ((px - cx) * sx < 0.0 and (py - cy) * sy < 0.0)
        for (cx, cy), (sx, sy) in zip(pts, corners, strict=True)
    ]
    to_g = [
        not ((gx - cx) * sx < 0.0 and (gy - cy) * sy < 0.0)
        for (cx, cy), (sx, sy) in zip(pts, corners, strict=True)
    ]
    best, best_len = None, math.inf
    for i, (cx, cy) in enumerate(pts):
        if not from_p[i]:
            continue
        a = math.hypot(cx - px, cy - py)
        if to_g[i]:
            length = a + math.hypot(gx - cx, gy - cy)
            if length < best_len:
                best, best_len = [(px, py), (cx, cy), (gx, gy)], length
        for j in ((i + 1) % 4, (i + 3) % 4):
            if to_g[j]:
                dx, dy = pts[j]
                length = a + 2 * e + math.hypot(gx - dx, gy - dy)
                if length < best_len:
                    best, best_len = [(px, py), (cx, cy), (dx, dy), (gx, gy)], length
    return best


def along(path, distance) -> tuple[float, float]:
    """The point ``distance`` along polyline ``path`` from its start (its end if shorter)."""
    for (ax, ay), (bx, by) in zip(path[:-1], path[1:], strict=True):
        seg = math.hypot(bx - ax, by - ay)
        if seg >= distance and seg > 0.0:
            k = distance / seg
            return (ax + k * (bx - ax), ay + k * (by - ay))
        distance -= seg
    return path[-1]


def add(a, b) -> tuple[float, float]:
    """The sum of two points (x, y)."""
    return (a[0] + b[0], a[1] + b[1])
