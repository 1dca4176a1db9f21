"""The compiled part: repro/worlds/soccer_control.py itself, compiled by Cython (its C types
in soccer_control.pxd) where Cython is at hand, with the Chipmunk calls it makes
(repro/worlds/_chipmunk_calls.pyx). Everything else is in pyproject.toml.

Without Cython, or where the C compiler fails (``optional=True``), the install still succeeds
and soccer runs the very same file interpreted: the same results, slower.
``-ffp-contract=off``: a compiler that fused a multiply and an add into one rounding would
change the doubles."""

from setuptools import setup

FLAGS = ["-O2", "-ffp-contract=off", "-fno-fast-math"]


def extensions() -> list:
    try:
        from Cython.Build import cythonize
    except ImportError:  # the interpreted module alone
        return []
    from setuptools import Extension

    modules = [Extension(f"repro.worlds.{name}", [f"repro/worlds/{name}.{kind}"],
                         extra_compile_args=FLAGS, optional=True)
               for name, kind in (("_chipmunk_calls", "pyx"), ("soccer_control", "py"))]
    # boundscheck off: the period reads index 0 and 1 of two-double position views alone
    return cythonize(modules, language_level=3, quiet=True,
                     compiler_directives={"boundscheck": False, "wraparound": False})


setup(ext_modules=extensions())
