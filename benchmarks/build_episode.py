"""What building one episode costs, with the walls made by Chipmunk's own constructors
(``fastpath.static_shapes``) and through pymunk's, alternating in one process.

    .venv/bin/python benchmarks/build_episode.py            # both worlds, 2000 episodes each

Prints microseconds per ``world.new_episode`` (the episode dropped at once, so freeing it
is counted too) for each way and their ratio, the median of five alternations.
"""

from __future__ import annotations

import argparse
import statistics
import time

from repro.worlds import fastpath, make_world


def per_episode(world, placements, n: int, raw_walls: bool) -> float:
    """Microseconds per built and dropped episode."""
    made = fastpath.static_shapes
    if not raw_walls:
        fastpath.static_shapes = lambda *a, **k: None  # geometry falls back to pymunk
    try:
        t0 = time.perf_counter()
        for i in range(n):
            world.new_episode(placements[i % len(placements)])
        return (time.perf_counter() - t0) / n * 1e6
    finally:
        fastpath.static_shapes = made


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=2000)
    args = ap.parse_args()
    for name in ("soccer", "tabletop"):
        world = make_world(name)
        places = world.evaluation_placements()
        world.new_episode(places[0])  # probes and imports
        c_us, py_us = [], []
        for _ in range(5):
            c_us.append(per_episode(world, places, args.episodes, True))
            py_us.append(per_episode(world, places, args.episodes, False))
        c, py = statistics.median(c_us), statistics.median(py_us)
        print(f"{name:9s} walls from C {c:7.0f} us, through pymunk {py:7.0f} us per episode "
              f"(pymunk / C {py / c:.2f})")


if __name__ == "__main__":
    main()
