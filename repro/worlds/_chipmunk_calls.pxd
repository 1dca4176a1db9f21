# Chipmunk's C functions as compiled code calls them (repro/worlds/_chipmunk_calls.pyx).

ctypedef struct cpVect:
    double x
    double y

ctypedef void (*space_step_fn)(void *space, double dt) noexcept
ctypedef void (*set_vect_fn)(void *body, cpVect v) noexcept
ctypedef void (*set_double_fn)(void *body, double a) noexcept


cdef class SpaceStep:
    cdef void *space
    cdef space_step_fn fn
    cdef object keep
    cpdef step(self, double dt)


cdef class ControlDrive:
    cdef void *body
    cdef set_vect_fn set_velocity
    cdef set_double_fn set_angle
    cdef object keep
    cpdef command(self, double vx, double vy, object angle=*)
