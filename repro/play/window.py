"""The pygame window of ``repro play``: the field from above and, with trained modules, the live
recognition panel (``repro.play.draw``).

Keys: arrows or WASD drive (omni-directional, at top speed; both of two keys: diagonally);
tabletop: also hold the left mouse button to drive toward the pointer, space or the right button
to grasp / release. Enter ends the demonstration (kept), Backspace discards it, Escape or
closing the window quits (the demonstration in progress is discarded); F12 saves the window
to the ``--screenshot`` file.

The loop is one control period per iteration: events, one ``Command``, one period of physics,
one recorded frame, one picture; in real time it then waits out the rest of the period.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable

from repro.errors import ReproError
from repro.play import draw
from repro.play.session import PlaySession
from repro.worlds.base import Command

CAPTION = ("repro play {world}: arrows/WASD drive{extra}, Enter: keep and next, "
           "Backspace: discard, Esc: quit")


def import_pygame():
    """pygame, imported now (it is the optional extra ``play``); ``ReproError`` without it."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError:
        raise ReproError("repro play needs pygame-ce: pip install 'repro[play]'") from None
    return pygame


def open_display(pygame, size: tuple[int, int]):
    """The window surface; ``ReproError`` when no display can show it. SDL falls back to an
    invisible offscreen driver when there is no display, so that counts as none unless asked
    for by ``SDL_VIDEODRIVER``."""
    hint = ("no display to open the window on: run it in a desktop session (DISPLAY or "
            "WAYLAND_DISPLAY set) or set SDL_VIDEODRIVER (e.g. SDL_VIDEODRIVER=dummy, headless)")
    explicit = bool(os.environ.get("SDL_VIDEODRIVER"))
    if (sys.platform.startswith(("linux", "freebsd")) and not explicit
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
        raise ReproError(hint)  # before SDL probes (and complains on stderr itself)
    try:
        pygame.display.init()
        driver = pygame.display.get_driver()
        if driver in ("offscreen", "dummy") and not explicit:
            raise ReproError(hint)
        return pygame.display.set_mode(size)
    except pygame.error as exc:
        raise ReproError(f"{hint} ({exc})") from None


class Controls:
    """Keys and mouse held now, turned into a ``Command`` at the world's top speed."""

    def __init__(self, pygame, speed: float, tabletop: bool, period: float):
        k = pygame
        self.directions = {
            k.K_RIGHT: (1, 0), k.K_d: (1, 0), k.K_LEFT: (-1, 0), k.K_a: (-1, 0),
            k.K_UP: (0, 1), k.K_w: (0, 1), k.K_DOWN: (0, -1), k.K_s: (0, -1),
        }
        self.speed, self.tabletop, self.period = speed, tabletop, period
        self.held: set[int] = set()
        self.grasp = False
        self.pointer = None  # world point the mouse drives toward while its button is held

    def command(self, here) -> Command | None:
        """The drive for the next period from the actor's position ``here`` (metres)."""
        dx = sum(self.directions[k][0] for k in self.held)
        dy = sum(self.directions[k][1] for k in self.held)
        if self.pointer is not None and not (dx or dy):
            ex, ey = self.pointer[0] - here[0], self.pointer[1] - here[1]
            d = math.hypot(ex, ey)
            if d > 1e-9:
                v = min(self.speed, d / self.period)  # slow down not to overshoot the pointer
                return Command(ex / d * v, ey / d * v, self.grasp)
        n = math.hypot(dx, dy)
        if n == 0:
            return Command(0.0, 0.0, self.grasp) if self.tabletop else None
        return Command(dx / n * self.speed, dy / n * self.speed, self.grasp)


def run_window(session: PlaySession, recognizer=None, realtime: bool = True,
               script: Callable[[int, PlaySession], None] | None = None,
               log: Callable[[str], None] = print, screenshot: str | None = None) -> list:
    """Run the window until the person quits; returns the kept demonstrations.

    ``screenshot``: a PNG file the window is saved to when F12 is pressed and, the last
    picture, when the window closes.
    ``recognizer``: a ``repro.studies.live.LiveRecognizer`` for the live panel, or None.
    ``script(period, session)``, when given, is called at the start of every period, before the
    events are read: a test posts its scripted events there (``pygame.event.post``).
    ``realtime=False`` runs as fast as it can (tests)."""
    pygame = import_pygame()
    world = session.world
    view = draw.View(world)
    width = draw.FIELD_PX + (draw.PANEL_PX if recognizer else 0)
    height = max(view.height, 400 if recognizer else 0)
    screen = open_display(pygame, (width, height))
    pygame.font.init()
    fonts = (pygame.font.Font(None, 18), pygame.font.Font(None, 24))
    grasps = bool(world.grasps)
    pygame.display.set_caption(CAPTION.format(
        world=world.name, extra=" (or hold the mouse), Space: grasp" if grasps else ""))
    controls = Controls(pygame, world.top_speed, grasps, world.control_period)
    clock = pygame.time.Clock()
    acting = world.frame_keys[0]
    period = 0
    trace = recognizer.update(session.frame) if recognizer else None
    try:
        while True:
            if script is not None:
                script(period, session)
            quit_now = False
            for ev in pygame.event.get():
                if ev.type == pygame.QUIT:
                    quit_now = True
                elif ev.type == pygame.KEYDOWN:
                    if ev.key == pygame.K_ESCAPE:
                        quit_now = True
                    elif ev.key in (pygame.K_RETURN, pygame.K_KP_ENTER):
                        _kept(session.finish(), trace, log)
                        trace = _restart(recognizer, session, controls)
                    elif ev.key == pygame.K_BACKSPACE:
                        session.discard()
                        trace = _restart(recognizer, session, controls)
                    elif ev.key == pygame.K_F12 and screenshot:
                        _save(pygame, screen, screenshot, log)
                    elif ev.key == pygame.K_SPACE and grasps:
                        controls.grasp = not controls.grasp
                    elif ev.key in controls.directions:
                        controls.held.add(ev.key)
                elif ev.type == pygame.KEYUP:
                    controls.held.discard(ev.key)
                elif grasps and ev.type == pygame.MOUSEBUTTONDOWN and ev.button == 3:
                    controls.grasp = not controls.grasp
                elif grasps and ev.type in (pygame.MOUSEBUTTONDOWN, pygame.MOUSEMOTION):
                    held = ev.button == 1 if ev.type == pygame.MOUSEBUTTONDOWN else ev.buttons[0]
                    controls.pointer = view.world(*ev.pos) if held else None
                elif grasps and ev.type == pygame.MOUSEBUTTONUP and ev.button == 1:
                    controls.pointer = None
            if quit_now:
                if screenshot:
                    _save(pygame, screen, screenshot, log)
                break
            if session.advance(controls.command(session.frame[acting])):
                _kept(session.done[-1], recognizer and recognizer.update(
                    session.done[-1].frames[-1]), log)
                trace = _restart(recognizer, session, controls)
            elif recognizer:
                trace = recognizer.update(session.frame)
            _show(pygame, screen, view, fonts, session, trace)
            period += 1
            if realtime:
                clock.tick(1.0 / world.control_period)
    finally:
        pygame.display.quit()
    return session.done


def _save(pygame, screen, path: str, log) -> None:
    pygame.image.save(screen, path)
    log(f"screenshot in {path}")


def _restart(recognizer, session, controls):
    controls.held.clear()
    controls.grasp, controls.pointer = False, None
    if recognizer is None:
        return None
    recognizer.reset()
    return recognizer.update(session.frame)


def _kept(demo, trace, log) -> None:
    goal = "goal reached" if demo.success else "ended by key"
    named = (f", recognized {' = '.join(trace.answer) or 'nothing'}" if trace is not None
             else "")
    log(f"demonstration {len(demo.frames)} frames ({goal}{named})")


def _show(pygame, screen, view, fonts, session: PlaySession, trace) -> None:
    screen.fill((255, 255, 255))
    n = len(session.done) + 1
    what = session.behavior or "free play"
    title = f"demonstration {n} ({what})   t = {session.times[-1]:.1f} s"
    screen.blit(fonts[1].render(title, True, (0, 0, 0)), (10, 10))
    draw.draw_field(pygame, screen, view, session.world, session.frame, fonts[0])
    if trace is not None:
        draw.draw_panel(pygame, screen, draw.FIELD_PX, screen.get_height(), trace,
                        session.times, max(10.0, session.times[-1]), *fonts)
    pygame.display.flip()
