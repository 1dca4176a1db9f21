"""Tiny protocols for the end-to-end tests: the whole pipeline in a second or two."""

from __future__ import annotations


def tiny_soccer(episodes: int = 6, seeds: int = 2, name: str = "tiny") -> str:
    """A soccer protocol of two behaviors, 8 placements, 40-period episodes (YAML text)."""
    return f"""\
name: {name}
world: {{name: soccer}}
behaviors: [approach_goal, shoot]
conditions:
  self: [{{learn: 3}}]
  observation: [{{observe: 1}}, {{learn: 2}}]
evaluation: {{placements: 8, demonstrations: 1, steps: 40}}
learner: {{episode_steps: 40}}
episodes: {episodes}
seeds: {seeds}
"""
