"""Drawing the window of ``repro play`` with pygame primitives (matplotlib, which draws the
GIFs, takes a large part of a control period per picture; these take about a millisecond).

The field is the world's own ``sketch`` (its picture as primitives, ``repro.worlds.base.Shape``)
over the region ``world.view()``; the panel follows ``repro.worlds.render.PanelFigure``."""

from __future__ import annotations

import numpy as np

from repro.palette import ROBOT_KEY, colors_for, rgb255

FIELD_PX = 600  # width of the field picture, pixels
PANEL_PX = 360  # width of the recognition panel, pixels


def module_colours(names) -> list[tuple[int, int, int]]:
    """Each module's colour, the one it has in every figure and GIF (``repro.palette``)."""
    return [rgb255(c) for c in colors_for(names).values()]


class View:
    """World metres to window pixels for ``world``'s field (and back, for the mouse)."""

    def __init__(self, world):
        (self.x0, self.x1), (self.y0, self.y1) = world.view()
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
    for shape in world.sketch(frame, actor="other"):
        if shape.kind == "rect":
            r = view.rect(pygame, *shape.xy, *shape.size)
            if shape.fill is not None:
                pygame.draw.rect(surface, shape.fill, r)
            if shape.edge is not None:
                pygame.draw.rect(surface, shape.edge, r, shape.width)
        elif shape.kind == "disc":
            _disc(pygame, surface, view, shape, font)
        else:
            pygame.draw.line(surface, shape.edge, view.px(*shape.xy), view.px(*shape.size),
                             shape.width)
        if shape.label and shape.kind != "disc":  # a disc writes its own
            img = font.render(shape.label, True, shape.ink)
            surface.blit(img, img.get_rect(center=view.px(*shape.centre())))
    key = font.render(ROBOT_KEY.replace("the demonstrator", "you"), True, (60, 60, 60))
    surface.blit(key, (FIELD_PX - 10 - key.get_width(), 28))  # under the title line


def _disc(pygame, surface, view, shape, font):
    c = view.px(*shape.xy)
    r = max(2, round(shape.size[0] * view.scale))
    if shape.fill is not None:
        pygame.draw.circle(surface, shape.fill, c, r)
    if shape.edge is not None:
        pygame.draw.circle(surface, shape.edge, c, r, shape.width)
    if shape.label:
        img = font.render(shape.label, True, shape.ink)
        surface.blit(img, img.get_rect(center=c))  # c: the disc's centre, shape.centre()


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
