# C types for compiling soccer_control.py itself with Cython (pure-Python mode: this file
# augments that module, and adds no rule of its own). setup.py builds it where Cython is at
# hand; without it soccer_control.py runs as it is.

cimport cython
from repro.worlds._chipmunk_calls cimport ControlDrive, SpaceStep
from libc cimport math  # math.cos, sin, atan2, asin, acos, sqrt: libm's, as CPython's

cdef object _hypot
cdef double _PI, _TWO_PI
cdef long _TO_GOAL, _TO_TEAMMATE, _BALL_TO_GOAL
cdef long _APPROACH_BALL, _APPROACH_GOAL, _APPROACH_TEAMMATE, _SHOOT, _N_GOALS

cpdef double wrap_angle(double a) except? -1.0
cpdef double angle_between(double ux, double uy, double vx, double vy) except? -1.0
cdef int _check_action(long action) except -1
cdef int _check_goal(long goal) except -1


@cython.final
cdef class SoccerRules:
    cdef readonly object params
    cdef readonly double control_period, robot_radius, ball_radius, approach_gap, wall_margin
    cdef readonly double field_length, field_width, robot_speed, avoid_gap, avoid_range
    cdef readonly double push_tolerance, orbit_gap, lateral_gain, shoot_x, shoot_y, gx, gy
    cdef readonly double ball_d2, goal_d2, mate_d2, pass_d2, bx0, bx1, by0, by1
    cdef readonly double x0, x1, y0, y1
    cdef readonly tuple goal, box, free
    cdef readonly bint position

    @cython.locals(ex=double, ey=double, d2=double)
    cpdef bint holds(self, long goal, double px, double py, double bx, double by, double tx,
                     double ty) except -1
    @cython.locals(f=long, goal=long)
    cpdef long flags(self, double px, double py, double bx, double by, double tx,
                     double ty) except -1
    @cython.locals(ubx=double, uby=double, ugx=double, ugy=double, utx=double, uty=double)
    cpdef tuple state(self, double dx, double dy, double bx, double by, double tx, double ty)
    @cython.locals(ux=double, uy=double, n=double, reach=double, x0=double, x1=double,
                   y0=double, y1=double, sx=double, sy=double, turned=bint)
    cpdef (double, double) push_direction(self, double bx, double by, double tx, double ty,
                                          double px, double py) except *
    @cython.locals(reach=double, need2=double, sx=double, sy=double)
    cdef bint _staging_free(self, double bx, double by, double cx, double cy, double ox,
                            double oy) except -1
    @cython.locals(reach=double, k=long, j=long, a=double, c=double, s_=double, cx=double,
                   cy=double)
    cpdef (double, double) clear_of(self, double bx, double by, double ux, double uy,
                                    double ox, double oy) except *
    @cython.locals(ex=double, ey=double, d=double, v=double)
    cdef (double, double) _goto(self, double px, double py, double qx, double qy) except *
    cdef (double, double) _clamp(self, double x, double y)
    @cython.locals(speed=double, cx=double, cy=double, d=double, target_d=double,
                   contact=double, clear=double, ahead=double, lateral=double, side=double,
                   ux=double, uy=double, off=double, heading=double)
    cdef (double, double) _avoid(self, double px, double py, double vx, double vy, double ox,
                                 double oy, double qx, double qy) except *
    @cython.locals(r=double, x0=double, x1=double, y0=double, y1=double, check_x=bint,
                   check_y=bint, k=long, i=long, a=double)
    cpdef bint arc_free(self, double bx, double by, double rho, double phi,
                        double delta) except -1
    cpdef bint inside(self, double x, double y)
    @cython.locals(lx=double, ly=double, n=double, cx=double, cy=double, along=double,
                   lateral=double, contact=double, side=double, off=double, vx=double,
                   vy=double, r=double)
    cpdef (double, double) via(self, double bx, double by, double tx, double ty, double ox,
                               double oy) except *
    @cython.locals(gx=double, gy=double, ux=double, uy=double, wx=double, wy=double,
                   delta=double, reach=double)
    cpdef bint behind(self, double px, double py, double bx, double by, double ox, double oy,
                      bint to_goal) except -1
    @cython.locals(ux=double, uy=double, contact=double, reach=double, wx=double, wy=double,
                   dist=double, delta=double, tol=double, speed=double, qx=double, qy=double,
                   nx=double, ny=double, lateral=double, vx=double, vy=double, s=double,
                   rho=double, side=double, phi=double, other=double, ex=double, ey=double,
                   d=double)
    cdef (double, double) _push(self, double px, double py, double bx, double by, double tx,
                                double ty, double ox, double oy) except *
    @cython.locals(vx=double, vy=double, hx=double, hy=double, gx=double, gy=double)
    cpdef (double, double, double) control(self, long action, double px, double py,
                                           double bx, double by, double tx,
                                           double ty) except *
    @cython.locals(vx=double, vy=double, heading=double)
    cpdef (double, double, double) command(self, long action, double px, double py,
                                           double bx, double by, double tx, double ty,
                                           double angle) except *


@cython.final
cdef class SoccerPeriod:
    cdef readonly SoccerRules rules
    cdef readonly long substeps, n
    cdef readonly double dt
    cdef double[::1] robot, ball, idle, angle
    cdef object first_step
    cdef SpaceStep settled
    cdef ControlDrive drive

    @cython.locals(vx=double, vy=double, angle=double)
    cpdef command(self, object action)
    cdef int _substep(self) except -1
    @cython.locals(rules=SoccerRules, hit=bint, k=long)
    cpdef bint run(self, long goal) except -1
    @cython.locals(rules=SoccerRules, stop_bit=long, flags=long, k=long, f=long, goal=long)
    cpdef long run_all(self, object stop_on) except? -1
    cpdef bint advance(self, object action, long goal) except -1
    cpdef long step(self, object action, object stop_on) except? -1
    cpdef tuple state(self)
