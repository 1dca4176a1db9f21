# cython: language_level=3
"""Chipmunk's step and a control body's setters called from compiled code as plain C calls
(the compiled soccer period's substeps; through cffi every call costs about a microsecond,
as much as the physics of a substep). The functions are looked up by name in pymunk's own
library (``ffi.addressof(lib, name)``) and used only when cffi reports the C type declared
here; ``repro.worlds.fastpath`` probes them before use. Without this module the same calls go
through cffi (``fastpath.stepper``, ``velocity_setter``, ``angle_setter``)."""

from libc.stdint cimport uintptr_t

# name -> the C type cffi must report for it, the signatures _chipmunk_calls.pxd declares
SIGNATURES = {
    "cpSpaceStep": "void(*)(struct cpSpace *, double)",
    "cpBodySetVelocity": "void(*)(struct cpBody *, struct cpVect)",
    "cpBodySetAngle": "void(*)(struct cpBody *, double)",
}


cdef uintptr_t _function(str name) except 0:
    from pymunk._chipmunk import ffi, lib

    pointer = ffi.addressof(lib, name)
    kind = ffi.typeof(pointer).cname
    if kind != SIGNATURES[name]:
        raise TypeError(f"pymunk's {name} is {kind}, not {SIGNATURES[name]}")
    return int(ffi.cast("uintptr_t", pointer))


cdef uintptr_t _address(handle) except 0:
    from pymunk._chipmunk import ffi

    address = int(ffi.cast("uintptr_t", handle))
    if address == 0:
        raise ValueError("a null Chipmunk handle")
    return address


cdef class SpaceStep:
    """``step(dt)``: ``cpSpaceStep`` of the pymunk ``space`` (seconds), for a space that has
    been stepped once through pymunk and has nothing pending (``fastpath.settled_stepper``'s
    condition). Holds the space."""

    def __init__(self, space):
        self.fn = <space_step_fn>_function("cpSpaceStep")
        self.space = <void *>_address(space._space)
        self.keep = space

    cpdef step(self, double dt):
        self.fn(self.space, dt)

    def steps(self, double dt, long n):
        """``n`` steps of ``dt`` seconds with no Python between them (the bare physics floor
        a benchmark compares a period against)."""
        cdef long i
        for i in range(n):
            self.fn(self.space, dt)


cdef class ControlDrive:
    """``command(vx, vy, angle=None)``: what ``geometry.Drive.command`` does to the kinematic
    ``body`` (m/s, rad), through ``cpBodySetVelocity`` and ``cpBodySetAngle``. Holds the
    body."""

    def __init__(self, body):
        self.set_velocity = <set_vect_fn>_function("cpBodySetVelocity")
        self.set_angle = <set_double_fn>_function("cpBodySetAngle")
        self.body = <void *>_address(body._body)
        self.keep = body

    cpdef command(self, double vx, double vy, object angle=None):
        cdef cpVect v
        v.x = vx
        v.y = vy
        self.set_velocity(self.body, v)
        if angle is not None:
            self.set_angle(self.body, <double>angle)
