"""Does a copied pymunk Space continue bit for bit as the original does?

    .venv/bin/python benchmarks/space_copy.py            # soccer, every evaluation placement
    .venv/bin/python benchmarks/space_copy.py --periods 20 --steps 120

Prefix reuse (resuming a rollout from the world another rollout saved at the point where the
two part) is exact only if a saved-and-restored world continues exactly as the original.
For each evaluation placement this runs ``--periods`` control periods of fixed actions,
copies the episode's space with ``copy.deepcopy`` (pymunk pickles bodies, shapes, joints and
the cached contacts), steps both ``--steps`` physics steps with the drives unchanged, and
compares every body's position, velocity, angle and spin bitwise. It also compares each
joint's accumulated impulse (``Constraint.impulse``), which Chipmunk uses to warm-start the
next step's solver, right after the copy.
"""

from __future__ import annotations

import argparse
import copy
import json

from repro.worlds import make_world


def bodies(space) -> list[tuple]:
    return [(tuple(b.position), tuple(b.velocity), b.angle, b.angular_velocity)
            for b in space.bodies]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("world", nargs="?", default="soccer")
    ap.add_argument("--periods", type=int, default=8)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    world = make_world(args.world, {})
    n_actions = len(world.actions)
    out = {"placements": 0, "continue_bitwise": 0, "impulses_copied": 0,
           "with_contacts": 0, "with_contacts_continue_bitwise": 0}
    for k, placement in enumerate(world.evaluation_placements("learner")):
        episode = world.new_episode(placement, "learner")
        for t in range(args.periods):
            episode.step((t + k) % n_actions)
        original = episode.space
        copied = copy.deepcopy(original)
        contacts = len(original._get_arbiters()) > 0
        impulses = ([c.impulse for c in original.constraints]
                    == [c.impulse for c in copied.constraints])
        for _ in range(args.steps):
            original.step(episode.dt)
            copied.step(episode.dt)
        same = bodies(original) == bodies(copied)
        out["placements"] += 1
        out["continue_bitwise"] += same
        out["impulses_copied"] += impulses
        out["with_contacts"] += contacts
        out["with_contacts_continue_bitwise"] += contacts and same
    if args.json:
        print(json.dumps(out))
        return
    print(f"{args.world}: {out['placements']} placements, {args.periods} periods then a copy, "
          f"{args.steps} steps on: the copy continues bit for bit from "
          f"{out['continue_bitwise']}; its joints' impulses equal the original's in "
          f"{out['impulses_copied']}; {out['with_contacts']} had contacts at the copy "
          f"({out['with_contacts_continue_bitwise']} of them continue bit for bit)")


if __name__ == "__main__":
    main()
