"""Drawing the window of ``repro play`` with pygame primitives (matplotlib, which draws the
GIFs, takes a large part of a control period per picture; these take about a millisecond).

The pictures follow ``SoccerWorld.draw`` / ``TabletopWorld.draw`` and
``repro.worlds.render.PanelFigure``: the same colours, the field from above, world y up."""

from __future__ import annotations

import numpy as np

from repro.palette import ROBOT_COLORS, ROBOT_KEY, colors_for, rgb255

FIELD_PX = 600  # width of the field picture, pixels
PANEL_PX = 360  # width of the recognition panel, pixels


def module_colours(names) -> list[tuple[int, int, int]]:
    """Each module's colour, the one it has in every figure and GIF (``repro.palette``)."""
    return [rgb255(c) for c in colors_for(names).values()]


class View:
    """World metres to window pixels for ``world``'s field (and back, for the mouse)."""

    def __init__(self, world):
        p = world.params
        if world.name == "soccer":
            self.x0, self.x1 = -0.3, p.field_length + p.goal_depth + 0.3
            self.y0, self.y1 = -0.3, p.field_width + 0.3
        else:
            self.x0, self.x1 = -0.03, p.table_width + 0.03
            self.y0, self.y1 = -0.03, p.table_depth + 0.03
        self.scale = FIELD_PX / (self.x1 - self.x0)  # pixels per metre
        self.height = int(round((self.y1 - self.y0) * self.scale)) + 40  # + a title line

    def px(self, x: float, y: float) -> tuple[int, int]:
        """Pixel of world point (x, y)."""
        return (int(round((x - self.x0) * self.scale)),
                int(round(40 + (self.y1 - y) * self.scale)))

    def world(self, px: int, py: int) -> tuple[float, float]:
        """World point of pixel (px, py)."""
        return (self.x0 + px / self.scale, self.y1 - (py - 40) / self.scale)

    def rect(self, pygame, x: float, y: float, w: float, h: float):
        """The pixel rectangle of the world rectangle with lower-left (x, y), size (w, h)."""
        left, top = self.px(x, y + h)
        return pygame.Rect(left, top, max(1, round(w * self.scale)), max(1, round(h * self.scale)))


def draw_field(pygame, surface, view: View, world, frame, font) -> None:
    """The field of ``frame`` (acted by the other robot / player) on ``surface``."""
    if world.name == "soccer":
        _soccer(pygame, surface, view, world.params, frame, font)
    else:
        _tabletop(pygame, surface, view, world, frame, font)
    key = font.render(ROBOT_KEY.replace("the demonstrator", "you"), True, (60, 60, 60))
    surface.blit(key, (FIELD_PX - 10 - key.get_width(), 28))  # under the title line


def _disc(pygame, surface, view, centre, radius, colour, font=None, letter=None):
    c = view.px(*centre)
    r = max(2, round(radius * view.scale))
    pygame.draw.circle(surface, colour, c, r)
    pygame.draw.circle(surface, (0, 0, 0), c, r, 1)
    if letter:
        img = font.render(letter, True, (255, 255, 255))
        surface.blit(img, img.get_rect(center=c))


def _soccer(pygame, s, v, p, frame, font):
    L, W, t = p.field_length, p.field_width, 0.1
    pygame.draw.rect(s, (90, 158, 75), v.rect(pygame, 0, 0, L, W))
    pygame.draw.rect(s, (232, 232, 232),
                     v.rect(pygame, L, p.goal_low, p.goal_depth, p.goal_high - p.goal_low))
    for x, y, w, h in (
        (-t, -t, L + 2 * t, t), (-t, W, L + 2 * t, t), (-t, 0, t, W),
        (L, 0, t, p.goal_low), (L, p.goal_high, t, W - p.goal_high),
        (L, p.goal_low - t, p.goal_depth + t, t), (L, p.goal_high, p.goal_depth + t, t),
        (L + p.goal_depth, p.goal_low, t, p.goal_high - p.goal_low),
    ):
        pygame.draw.rect(s, (64, 64, 64), v.rect(pygame, x, y, w, h))
    pygame.draw.line(s, (255, 255, 255), v.px(L / 2, 0), v.px(L / 2, W))
    _disc(pygame, s, v, frame["teammate"], p.robot_radius, rgb255(ROBOT_COLORS["learner"]), font,
          "L")
    _disc(pygame, s, v, frame["demonstrator"], p.robot_radius, rgb255(ROBOT_COLORS["other"]),
          font, "O")
    _disc(pygame, s, v, frame["ball"], p.ball_radius, (255, 140, 0))


def _tabletop(pygame, s, v, world, frame, font):
    p = world.params
    pygame.draw.rect(s, (232, 220, 196), v.rect(pygame, 0, 0, p.table_width, p.table_depth))
    pygame.draw.rect(s, (107, 90, 62), v.rect(pygame, 0, 0, p.table_width, p.table_depth), 2)
    ha, h = p.area_size / 2, p.box_size / 2
    for (cx, cy), colour in zip((p.magenta_area, p.cyan_area),
                                ((255, 166, 255), (166, 255, 255))):
        pygame.draw.rect(s, colour, v.rect(pygame, cx - ha, cy - ha, p.area_size, p.area_size))
    for key, colour in (("red_box", (255, 0, 0)), ("blue_box", (0, 0, 255))):
        bx, by = (float(c) for c in frame[key])
        r = v.rect(pygame, bx - h, by - h, p.box_size, p.box_size)
        pygame.draw.rect(s, colour, r)
        pygame.draw.rect(s, (0, 0, 0), r, 1)
    _disc(pygame, s, v, p.learner_rest, p.palm_radius, (242, 201, 160), font, "L")
    _disc(pygame, s, v, frame["palm"], p.palm_radius, (160, 160, 160), font, "O")


def draw_panel(pygame, surface, left: int, height: int, trace, times, t_max: float,
               font, big) -> None:
    """The recognition panel at x = ``left``: a bar of every module's reliability (the
    threshold dashed), the behavior recognized now, and every module's value over ``times``
    (seconds) on an axis to ``t_max``."""
    names, g, values = trace.names, trace.reliabilities, trace.values
    now = g.shape[1] - 1
    named = trace.recognized[now]
    surface.blit(big.render(f"recognized: {named or '-'}", True, (0, 0, 0)), (left + 10, 8))
    label_w, bar_w, row = 150, PANEL_PX - 162, 22
    top = 44
    colours = module_colours(names)
    for i, name in enumerate(names):
        y = top + i * row
        colour = colours[i]
        pygame.draw.rect(surface, colour, pygame.Rect(left + 6, y + 3, 10, 10))  # the key
        surface.blit(font.render(name, True, (0, 0, 0)), (left + 20, y + 3))
        x0 = left + label_w
        pygame.draw.rect(surface, (230, 230, 230), pygame.Rect(x0, y, bar_w, row - 6))
        w = int(round(float(g[i, now]) * bar_w))
        if w:
            pygame.draw.rect(surface, colour, pygame.Rect(x0, y, w, row - 6))
        if name == named:
            pygame.draw.rect(surface, (0, 0, 0), pygame.Rect(x0, y, max(w, 2), row - 6), 2)
    xt = left + label_w + int(round(trace.threshold * bar_w))
    for y in range(top - 4, top + len(names) * row, 6):  # dashed threshold line
        pygame.draw.line(surface, (0, 0, 0), (xt, y), (xt, y + 3))
    surface.blit(font.render(f"reliability g, threshold {trace.threshold:g}", True,
                             (80, 80, 80)), (left + label_w, top + len(names) * row))
    # value traces, on axes with their scale; the colours are the bars' (the names above)
    y0, y1 = top + len(names) * row + 40, height - 36
    x0, x1 = left + 44, left + PANEL_PX - 12
    grey = (80, 80, 80)
    pygame.draw.rect(surface, (0, 0, 0), pygame.Rect(x0, y0, x1 - x0, y1 - y0), 1)
    surface.blit(font.render("value V' of each module (colours as the names)", True, grey),
                 (x0, y0 - 16))
    vmax = max(float(np.max(values)), 1e-9) * 1.05
    for frac in (0.0, 0.5, 1.0):  # ticks and labels of both axes
        yy = int(round(y1 - (y1 - y0) * frac))
        pygame.draw.line(surface, (0, 0, 0), (x0 - 4, yy), (x0, yy))
        img = font.render(f"{vmax * frac:.2g}", True, grey)
        surface.blit(img, (x0 - 6 - img.get_width(), yy - img.get_height() // 2))
        xx = int(round(x0 + (x1 - x0) * frac))
        pygame.draw.line(surface, (0, 0, 0), (xx, y1), (xx, y1 + 4))
        img = font.render(f"{t_max * frac:.3g}", True, grey)
        surface.blit(img, (xx - img.get_width() // 2, y1 + 5))
    surface.blit(font.render("t [s]", True, grey), (x1 - 30, y1 + 18))
    t = np.asarray(times, dtype=float)
    for i in range(len(names)):
        pts = [(x0 + (x1 - x0) * float(t[k]) / t_max, y1 - (y1 - y0) * float(values[i, k]) / vmax)
               for k in range(values.shape[1])]
        if len(pts) > 1:
            pygame.draw.lines(surface, colours[i], False, pts, 2)
