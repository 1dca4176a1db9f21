"""The registry mechanism of every variant family, ``repro.registry`` (kept importable here
for code that names it by its place in the learning core)."""

from repro.registry import Member, Registry

__all__ = ["Member", "Registry"]
