"""The compiled parts: each world's control period in C (repro/worlds/_soccer_period.c,
repro/worlds/_tabletop_period.c, with Python's float semantics from _pyfloat.h). Everything
else is in pyproject.toml.

``optional=True``: where no C compiler is at hand the install still succeeds, and the worlds
run their Python periods (the reference the C code must match to the bit; the same results,
slower). ``-ffp-contract=off``: a compiler that fused a multiply and an add into one rounding
would change the doubles."""

from setuptools import Extension, setup

FLAGS = ["-O2", "-ffp-contract=off", "-fno-fast-math"]

setup(ext_modules=[
    Extension(f"repro.worlds._{world}_period", sources=[f"repro/worlds/_{world}_period.c"],
              depends=["repro/worlds/_pyfloat.h"], extra_compile_args=FLAGS, optional=True)
    for world in ("soccer", "tabletop")
])
