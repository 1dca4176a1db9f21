"""The one compiled part: the soccer world's control period in C
(repro/worlds/_soccer_period.c). Everything else is in pyproject.toml.

``optional=True``: where no C compiler is at hand the install still succeeds, and the soccer
world runs its Python controllers (the reference the C code must match to the bit; same
results, slower). ``-ffp-contract=off``: a compiler that fused a multiply and an add into one
rounding would change the doubles."""

from setuptools import Extension, setup

setup(ext_modules=[Extension(
    "repro.worlds._soccer_period",
    sources=["repro/worlds/_soccer_period.c"],
    extra_compile_args=["-O2", "-ffp-contract=off", "-fno-fast-math"],
    optional=True,
)])
