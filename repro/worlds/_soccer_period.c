/* The soccer world's control period in C: the four action controllers of
 * repro/worlds/soccer_control.py, the drive command of SoccerEpisode._command, the substep
 * loop of SoccerEpisode.advance with its one goal check, and SoccerEpisode.state.
 *
 * The Python code is the reference and stays in use wherever this module is not built or a
 * fast path is off; this file must give the same doubles: every operation is the one the
 * Python code performs, in its order, with Python's own float semantics where C's differ
 * (_pyfloat.h says which and how).
 *
 * Chipmunk is reached through function pointers and body addresses handed over by
 * repro/worlds/fastpath.py, which probes the struct offsets used here before any use. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>

#include "_pyfloat.h"

typedef struct { double x, y; } vec;  /* Chipmunk's cpVect, passed by value */
typedef void (*space_step_fn)(void *space, double dt);
typedef void (*set_velocity_fn)(void *body, vec v);
typedef void (*set_angle_fn)(void *body, double a);

enum { TO_GOAL, TO_TEAMMATE, BALL_TO_GOAL, BALL_TO_TEAMMATE, N_ACTIONS };
enum { APPROACH_BALL, APPROACH_GOAL, APPROACH_TEAMMATE, SHOOT, PASS, N_GOALS };

/* The world's numbers, in this order in the constructor's tuple (see soccer.py). */
enum {
    C_ROBOT_RADIUS, C_BALL_RADIUS, C_APPROACH_GAP, C_WALL_MARGIN, C_FIELD_LENGTH,
    C_FIELD_WIDTH, C_ROBOT_SPEED, C_CONTROL_PERIOD, C_AVOID_GAP, C_AVOID_RANGE,
    C_PUSH_TOLERANCE, C_ORBIT_GAP, C_LATERAL_GAIN, C_SHOOT_X, C_SHOOT_Y, C_GOAL_X, C_GOAL_Y,
    C_FREE_X0, C_FREE_X1, C_FREE_Y0, C_FREE_Y1, C_BOX_X0, C_BOX_X1, C_BOX_Y0, C_BOX_Y1,
    C_BALL_D2, C_GOAL_D2, C_MATE_D2, C_PASS_D2, C_DT, N_CONSTS
};

typedef struct {
    PyObject_HEAD
    double c[N_CONSTS];
    int substeps;
    int position;            /* the positioning reading of the ball actions */
    void *space;
    char *robot, *ball, *idle, *control;   /* cpBody addresses */
    Py_ssize_t pos_offset, angle_offset;   /* byte offsets of cpBody.p and cpBody.a */
    space_step_fn step;
    set_velocity_fn set_velocity;
    set_angle_fn set_angle;
    PyObject *keep;          /* what owns the addresses above (the episode's space, bodies) */
} Period;

static double wrap(double a) { return py_mod(a + M_PI, 2.0 * M_PI) - M_PI; }

static double angle_between(double ux, double uy, double vx, double vy)
{
    return fabs(atan2(ux * vy - uy * vx, ux * vx + uy * vy));
}

static int inside(const Period *s, double x, double y)
{
    const double *c = s->c;
    return c[C_FREE_X0] <= x && x <= c[C_FREE_X1] && c[C_FREE_Y0] <= y && y <= c[C_FREE_Y1];
}

static double reach_of(const double *c)
{
    return c[C_ROBOT_RADIUS] + c[C_BALL_RADIUS] + c[C_APPROACH_GAP];
}

static void push_direction(const Period *s, double bx, double by, double tx, double ty,
                           double px, double py, double *oux, double *ouy)
{
    const double *c = s->c;
    double ux = tx - bx, uy = ty - by;
    double n = hyp(ux, uy);
    if (n < 1e-9) {
        ux = bx - px;
        uy = by - py;
        n = hyp(ux, uy);
        if (n == 0.0)
            n = 1.0;
    }
    ux = ux / n;
    uy = uy / n;
    double reach = reach_of(c);
    double x0 = c[C_FREE_X0], x1 = c[C_FREE_X1], y0 = c[C_FREE_Y0], y1 = c[C_FREE_Y1];
    double sx = ux >= 0.0 ? 1.0 : -1.0;
    double sy = uy >= 0.0 ? 1.0 : -1.0;
    int turned = 0;
    if (bx - ux * reach > x1) {
        ux = py_max(ux, py_min(0.0, (bx - x1) / reach));
        turned = 1;
    } else if (bx - ux * reach < x0) {
        ux = py_min(ux, py_max(0.0, (bx - x0) / reach));
        turned = 1;
    }
    if (turned) {
        uy = sy * sqrt(py_max(0.0, 1.0 - ux * ux));
        if (uy == 0.0 && ux == 0.0)
            uy = by < 0.5 * c[C_FIELD_WIDTH] ? 1.0 : -1.0;
    }
    turned = 0;
    if (by - uy * reach > y1) {
        uy = py_max(uy, py_min(0.0, (by - y1) / reach));
        turned = 1;
    } else if (by - uy * reach < y0) {
        uy = py_min(uy, py_max(0.0, (by - y0) / reach));
        turned = 1;
    }
    if (turned) {
        if (ux == 0.0)
            sx = bx < 0.5 * c[C_FIELD_LENGTH] ? 1.0 : -1.0;
        else if (ux < 0.0)
            sx = -1.0;
        ux = sx * sqrt(py_max(0.0, 1.0 - uy * uy));
    }
    *oux = ux;
    *ouy = uy;
}

static int staging_free(double bx, double by, double cx, double cy, double reach,
                        double ox, double oy, double need2)
{
    double sx = bx - cx * reach, sy = by - cy * reach;
    return pow(sx - ox, 2.0) + pow(sy - oy, 2.0) >= need2;
}

static void clear_of(const Period *s, double bx, double by, double *ux, double *uy,
                     double ox, double oy)
{
    const double *c = s->c;
    double reach = reach_of(c);
    double need2 = pow(2.0 * c[C_ROBOT_RADIUS] + c[C_WALL_MARGIN], 2.0);
    if (staging_free(bx, by, *ux, *uy, reach, ox, oy, need2))
        return;
    for (int k = 1; k < 13; k++) {
        double angles[2] = {0.1309 * k, -0.1309 * k};
        for (int j = 0; j < 2; j++) {
            double co = cos(angles[j]), si = sin(angles[j]);
            double cx = co * *ux - si * *uy, cy = si * *ux + co * *uy;
            if (staging_free(bx, by, cx, cy, reach, ox, oy, need2)
                && inside(s, bx - cx * reach, by - cy * reach)) {
                *ux = cx;
                *uy = cy;
                return;
            }
        }
    }
}

static void go_to(const Period *s, double px, double py, double qx, double qy,
                  double *vx, double *vy)
{
    double ex = qx - px, ey = qy - py;
    double d = hyp(ex, ey);
    if (d < 1e-9) {
        *vx = 0.0;
        *vy = 0.0;
        return;
    }
    double v = py_min(s->c[C_ROBOT_SPEED], d / s->c[C_CONTROL_PERIOD]);
    *vx = ex / d * v;
    *vy = ey / d * v;
}

static void clamp(const Period *s, double x, double y, double *ox, double *oy)
{
    const double *c = s->c;
    *ox = py_min(py_max(x, c[C_FREE_X0]), c[C_FREE_X1]);
    *oy = py_min(py_max(y, c[C_FREE_Y0]), c[C_FREE_Y1]);
}

static void avoid(const Period *s, double px, double py, double *vx, double *vy,
                  double ox, double oy, double qx, double qy)
{
    const double *c = s->c;
    double speed = hyp(*vx, *vy);
    if (speed < 1e-9)
        return;
    double cx = ox - px, cy = oy - py;
    double d = hyp(cx, cy);
    double target_d = hyp(qx - px, qy - py);
    double contact = 2.0 * c[C_ROBOT_RADIUS];
    double clear = py_min(contact + c[C_AVOID_GAP], py_max(contact, hyp(qx - ox, qy - oy)));
    double ahead = (cx * *vx + cy * *vy) / speed;
    if (ahead <= 0.0 || d > c[C_AVOID_RANGE] + clear)
        return;
    double lateral = (*vx * cy - *vy * cx) / speed;
    if (fabs(lateral) >= clear || ahead - clear > target_d)
        return;
    double side = lateral >= 0.0 ? -1.0 : 1.0;
    double ux = cx / d, uy = cy / d;
    if (!inside(s, ox - side * uy * clear, oy + side * ux * clear))
        side = -side;
    double off = asin(py_min(1.0, clear / d));
    double heading = atan2(cy, cx) + side * off;
    *vx = speed * cos(heading);
    *vy = speed * sin(heading);
}

static int arc_free(const Period *s, double bx, double by, double rho, double phi,
                    double delta)
{
    const double *c = s->c;
    double r = rho * 1.000001;
    double x0 = c[C_FREE_X0], x1 = c[C_FREE_X1], y0 = c[C_FREE_Y0], y1 = c[C_FREE_Y1];
    int check_x = !(x0 <= bx - r && bx + r <= x1);
    int check_y = !(y0 <= by - r && by + r <= y1);
    if (!(check_x || check_y))
        return 1;
    long k = (long)(fabs(delta) / 0.25);
    if (k < 1)
        k = 1;
    for (long i = 1; i <= k; i++) {
        double a = phi + delta * (double)i / (double)k;
        if (check_x) {
            double x = bx + rho * cos(a);
            if (!(x0 <= x && x <= x1))
                return 0;
        }
        if (check_y) {
            double y = by + rho * sin(a);
            if (!(y0 <= y && y <= y1))
                return 0;
        }
    }
    return 1;
}

static void via(const Period *s, double bx, double by, double tx, double ty, double ox,
                double oy, double *gx, double *gy)
{
    const double *c = s->c;
    double lx = tx - bx, ly = ty - by;
    double n = hyp(lx, ly);
    *gx = tx;
    *gy = ty;
    if (n < 1e-9)
        return;
    lx = lx / n;
    ly = ly / n;
    double cx = ox - bx, cy = oy - by;
    double along = cx * lx + cy * ly;
    double lateral = lx * cy - ly * cx;
    double contact = c[C_ROBOT_RADIUS] + c[C_BALL_RADIUS];
    if (along <= 0.0 || along >= n || fabs(lateral) >= contact + c[C_AVOID_GAP])
        return;
    double side = lateral >= 0.0 ? -1.0 : 1.0;
    double off = contact + 2.0 * c[C_AVOID_GAP];
    double vx = ox - side * ly * off, vy = oy + side * lx * off;
    double r = c[C_BALL_RADIUS] + c[C_WALL_MARGIN];
    if (!(r <= vx && vx <= c[C_FIELD_LENGTH] - r && r <= vy && vy <= c[C_FIELD_WIDTH] - r)) {
        vx = ox + side * ly * off;
        vy = oy - side * lx * off;
    }
    *gx = vx;
    *gy = vy;
}

static void push(const Period *s, double px, double py, double bx, double by, double tx,
                 double ty, double ox, double oy, double *vx, double *vy)
{
    const double *c = s->c;
    double ux, uy;
    push_direction(s, bx, by, tx, ty, px, py, &ux, &uy);
    clear_of(s, bx, by, &ux, &uy, ox, oy);
    double contact = c[C_ROBOT_RADIUS] + c[C_BALL_RADIUS];
    double reach = contact + c[C_APPROACH_GAP];
    double wx = px - bx, wy = py - by;
    double dist = hyp(wx, wy);
    double delta = wrap(atan2(-uy, -ux) - atan2(wy, wx));
    double tol = c[C_PUSH_TOLERANCE], speed = c[C_ROBOT_SPEED];
    double qx, qy;
    if (s->position && fabs(delta) <= tol && dist <= reach + c[C_ORBIT_GAP]) {
        clamp(s, bx - ux * reach, by - uy * reach, &qx, &qy);
        go_to(s, px, py, qx, qy, vx, vy);
        return;
    }
    if (fabs(delta) <= tol && dist <= reach + c[C_ORBIT_GAP]) {
        double nx = -uy, ny = ux;
        double lateral = wx * nx + wy * ny;
        double x = speed * ux - c[C_LATERAL_GAIN] * lateral * nx;
        double y = speed * uy - c[C_LATERAL_GAIN] * lateral * ny;
        double sp = hyp(x, y);
        if (sp > speed) {
            x = x / sp * speed;
            y = y / sp * speed;
        }
        *vx = x;
        *vy = y;
        return;
    }
    double rho = contact + c[C_ORBIT_GAP];
    if (dist > rho && fabs(delta) <= acos(py_min(1.0, rho / dist)) + tol) {
        clamp(s, bx - ux * reach, by - uy * reach, &qx, &qy);
        go_to(s, px, py, qx, qy, vx, vy);
        avoid(s, px, py, vx, vy, ox, oy, qx, qy);
        return;
    }
    double side = delta >= 0.0 ? 1.0 : -1.0;
    double phi = atan2(wy, wx);
    if (!arc_free(s, bx, by, rho, phi, delta)) {
        double other = delta - 2.0 * M_PI * side;
        if (arc_free(s, bx, by, rho, phi, other)) {
            side = -side;
            delta = other;
        }
    }
    if (dist > rho)
        phi += side * acos(rho / dist);
    phi += side * py_min(fabs(delta), 0.8);
    clamp(s, bx + rho * cos(phi), by + rho * sin(phi), &qx, &qy);
    double ex = qx - px, ey = qy - py;
    double d = hyp(ex, ey);
    if (d < 1e-9) {
        *vx = 0.0;
        *vy = 0.0;
        return;
    }
    *vx = ex / d * speed;
    *vy = ey / d * speed;
    avoid(s, px, py, vx, vy, ox, oy, qx, qy);
}

static const double *at(const char *body, Py_ssize_t offset)
{
    return (const double *)(body + offset);
}

static int control(const Period *s, long action, double px, double py, double bx, double by,
                   double tx, double ty, double angle, double *vx_out, double *vy_out,
                   double *angle_out);

/* SoccerWorld._control, then the drive command of SoccerEpisode._command; action -1 is
 * None (hold still). Returns -1 with a Python error set on failure. */
static int command(Period *s, long action)
{
    if (action == -1 && s->space) {
        vec v = {0.0, 0.0};
        s->set_velocity(s->control, v);
        return 0;
    }
    if (!s->space) {
        PyErr_SetString(PyExc_RuntimeError, "this Period has no episode (controller only)");
        return -1;
    }
    const double *p = at(s->robot, s->pos_offset), *b = at(s->ball, s->pos_offset),
                 *t = at(s->idle, s->pos_offset);
    double vx, vy, angle;
    if (control(s, action, p[0], p[1], b[0], b[1], t[0], t[1],
                at(s->robot, s->angle_offset)[0], &vx, &vy, &angle) < 0)
        return -1;
    vec v = {vx, vy};
    s->set_velocity(s->control, v);
    s->set_angle(s->control, angle);
    return 0;
}

/* SoccerWorld._control for the actor at p, then the commanded angle kept near the body's
 * angle now (the gear turns the shorter way), as SoccerEpisode._command computes them. */
static int control(const Period *s, long action, double px, double py, double bx, double by,
                   double tx, double ty, double angle, double *vx_out, double *vy_out,
                   double *angle_out)
{
    const double *c = s->c;
    double vx, vy, heading, hx, hy, gx, gy;
    if (action < 0 || action >= N_ACTIONS) {
        PyErr_Format(PyExc_ValueError, "no action %ld in soccer (0..%d or None)", action,
                     N_ACTIONS - 1);
        return -1;
    }
    if (action == TO_GOAL) {
        go_to(s, px, py, c[C_GOAL_X], c[C_GOAL_Y], &vx, &vy);
        avoid(s, px, py, &vx, &vy, tx, ty, c[C_GOAL_X], c[C_GOAL_Y]);
        heading = atan2(c[C_GOAL_Y] - py, c[C_GOAL_X] - px);
    } else if (action == TO_TEAMMATE) {
        go_to(s, px, py, tx, ty, &vx, &vy);
        heading = atan2(ty - py, tx - px);
    } else {
        if (action == BALL_TO_GOAL) {
            hx = c[C_SHOOT_X];
            hy = c[C_SHOOT_Y];
            via(s, bx, by, hx, hy, tx, ty, &gx, &gy);
        } else {
            gx = hx = tx;
            gy = hy = ty;
        }
        push(s, px, py, bx, by, gx, gy, tx, ty, &vx, &vy);
        heading = atan2(hy - py, hx - px);
    }
    if (PyErr_Occurred())
        return -1;
    *vx_out = vx;
    *vy_out = vy;
    *angle_out = angle + wrap(heading - angle);
    return 0;
}

static int action_of(PyObject *obj, long *action)
{
    if (obj == Py_None) {
        *action = -1;
        return 0;
    }
    *action = PyLong_AsLong(obj);  /* any integer, numpy's included (through __index__) */
    if (*action == -1 && PyErr_Occurred())
        return -1;
    if (*action == -1) {  /* -1 stands for None here; as an action it does not exist */
        PyErr_Format(PyExc_ValueError, "no action -1 in soccer (0..%d or None)",
                     N_ACTIONS - 1);
        return -1;
    }
    return 0;
}

static PyObject *Period_command(Period *s, PyObject *arg)
{
    long action;
    if (action_of(arg, &action) < 0 || command(s, action) < 0)
        return NULL;
    Py_RETURN_NONE;
}

static PyObject *Period_control(Period *s, PyObject *args)
{
    long action;
    double px, py, bx, by, tx, ty, angle, vx, vy, cmd;
    if (!PyArg_ParseTuple(args, "lddddddd", &action, &px, &py, &bx, &by, &tx, &ty, &angle)
        || control(s, action, px, py, bx, by, tx, ty, angle, &vx, &vy, &cmd) < 0)
        return NULL;
    return Py_BuildValue("(ddd)", vx, vy, cmd);
}

static PyObject *Period_advance(Period *s, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "advance(action, goal) takes two arguments");
        return NULL;
    }
    long action, goal = PyLong_AsLong(args[1]);
    if (goal == -1 && PyErr_Occurred())
        return NULL;
    if (goal < 0 || goal >= N_GOALS) {
        PyErr_Format(PyExc_ValueError, "no goal %ld in soccer (0..%d)", goal, N_GOALS - 1);
        return NULL;
    }
    if (action_of(args[0], &action) < 0 || command(s, action) < 0)
        return NULL;
    const double *c = s->c, dt = c[C_DT];
    const double *pa = at(s->robot, s->pos_offset), *pb = at(s->ball, s->pos_offset),
                 *pc = at(s->idle, s->pos_offset);
    const double goal_point[2] = {c[C_GOAL_X], c[C_GOAL_Y]};
    int n = 0, hit = 0;
    if (goal == SHOOT) {
        double x0 = c[C_BOX_X0], x1 = c[C_BOX_X1], y0 = c[C_BOX_Y0], y1 = c[C_BOX_Y1];
        for (n = 1; n <= s->substeps; n++) {
            s->step(s->space, dt);
            double bx = pb[0], by = pb[1];
            if (x0 < bx && bx <= x1 && y0 <= by && by <= y1) {
                hit = 1;
                break;
            }
        }
    } else {
        const double *p, *q;
        double d2;
        switch (goal) {
        case APPROACH_BALL: p = pa; q = pb; d2 = c[C_BALL_D2]; break;
        case APPROACH_GOAL: p = pa; q = goal_point; d2 = c[C_GOAL_D2]; break;
        case APPROACH_TEAMMATE: p = pa; q = pc; d2 = c[C_MATE_D2]; break;
        default: p = pb; q = pc; d2 = c[C_PASS_D2]; break;
        }
        for (n = 1; n <= s->substeps; n++) {
            s->step(s->space, dt);
            double ex = q[0] - p[0], ey = q[1] - p[1];
            if (ex * ex + ey * ey <= d2) {
                hit = 1;
                break;
            }
        }
    }
    if (n > s->substeps)
        n = s->substeps;
    return Py_BuildValue("(Oi)", hit ? Py_True : Py_False, n);
}

/* SoccerEpisode.step's substep loop: every goal predicate at every substep, as bits of one
 * int (bit i is behavior i), stopping at a substep where bit stop_on holds (-1: none). */
static PyObject *Period_step(Period *s, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "step(action, stop_on) takes two arguments");
        return NULL;
    }
    long action, stop_on = -1;
    if (args[1] != Py_None) {
        stop_on = PyLong_AsLong(args[1]);
        if (stop_on == -1 && PyErr_Occurred())
            return NULL;
    }
    if ((stop_on < 0 && args[1] != Py_None) || stop_on >= N_GOALS) {
        PyErr_Format(PyExc_ValueError, "no goal %ld in soccer (0..%d)", stop_on, N_GOALS - 1);
        return NULL;
    }
    if (action_of(args[0], &action) < 0 || command(s, action) < 0)
        return NULL;
    const double *c = s->c, dt = c[C_DT];
    const double *pa = at(s->robot, s->pos_offset), *pb = at(s->ball, s->pos_offset),
                 *pc = at(s->idle, s->pos_offset);
    long stop_bit = stop_on < 0 ? 0 : 1L << stop_on, flags = 0;
    int n;
    for (n = 1; n <= s->substeps; n++) {
        s->step(s->space, dt);
        double px = pa[0], py = pa[1], bx = pb[0], by = pb[1], tx = pc[0], ty = pc[1];
        long f = 0;
        double ex = bx - px, ey = by - py;
        if (ex * ex + ey * ey <= c[C_BALL_D2])
            f = 1;
        ex = c[C_GOAL_X] - px;
        ey = c[C_GOAL_Y] - py;
        if (ex * ex + ey * ey <= c[C_GOAL_D2])
            f |= 2;
        ex = tx - px;
        ey = ty - py;
        if (ex * ex + ey * ey <= c[C_MATE_D2])
            f |= 4;
        if (c[C_BOX_X0] < bx && bx <= c[C_BOX_X1] && c[C_BOX_Y0] <= by && by <= c[C_BOX_Y1])
            f |= 8;
        ex = tx - bx;
        ey = ty - by;
        if (ex * ex + ey * ey <= c[C_PASS_D2])
            f |= 16;
        flags |= f;
        if (f & stop_bit)
            break;
    }
    if (n > s->substeps)
        n = s->substeps;
    return Py_BuildValue("(li)", flags, n);
}

static PyObject *Period_state(Period *s, PyObject *Py_UNUSED(ignored))
{
    const double *c = s->c;
    if (!s->space) {
        PyErr_SetString(PyExc_RuntimeError, "this Period has no episode (controller only)");
        return NULL;
    }
    const double *p = at(s->robot, s->pos_offset), *b = at(s->ball, s->pos_offset),
                 *t = at(s->idle, s->pos_offset);
    double dx = p[0], dy = p[1];
    double ubx = b[0] - dx, uby = b[1] - dy;
    double ugx = c[C_GOAL_X] - dx, ugy = c[C_GOAL_Y] - dy;
    double utx = t[0] - dx, uty = t[1] - dy;
    double d_b = hyp(ubx, uby), d_g = hyp(ugx, ugy), d_r = hyp(utx, uty);
    if (PyErr_Occurred())
        return NULL;
    return Py_BuildValue("(ddddd)", d_b, d_g, d_r, angle_between(ubx, uby, ugx, ugy),
                         angle_between(ubx, uby, utx, uty));
}

static void *address(PyObject *obj)
{
    return PyLong_AsVoidPtr(obj);
}

static PyObject *Period_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    PyObject *consts, *ptrs, *keep;
    int substeps, position;
    Py_ssize_t pos_offset, angle_offset;
    static char *names[] = {"consts", "substeps", "position", "addresses", "pos_offset",
                            "angle_offset", "keep", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!ipO!nnO", names, &PyTuple_Type, &consts,
                                     &substeps, &position, &PyTuple_Type, &ptrs, &pos_offset,
                                     &angle_offset, &keep))
        return NULL;
    if (PyTuple_GET_SIZE(consts) != N_CONSTS || PyTuple_GET_SIZE(ptrs) != 8 || substeps < 1) {
        PyErr_Format(PyExc_ValueError,
                     "Period needs %d numbers, 8 addresses and at least one substep",
                     N_CONSTS);
        return NULL;
    }
    Period *s = (Period *)type->tp_alloc(type, 0);
    if (!s)
        return NULL;
    for (int i = 0; i < N_CONSTS; i++) {
        s->c[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(consts, i));
    }
    void *a[8];
    for (int i = 0; i < 8; i++)
        a[i] = address(PyTuple_GET_ITEM(ptrs, i));
    if (PyErr_Occurred()) {
        Py_DECREF(s);
        return NULL;
    }
    s->substeps = substeps;
    s->position = position;
    s->space = a[0];
    s->robot = a[1];
    s->ball = a[2];
    s->idle = a[3];
    s->control = a[4];
    s->step = (space_step_fn)a[5];
    s->set_velocity = (set_velocity_fn)a[6];
    s->set_angle = (set_angle_fn)a[7];
    s->pos_offset = pos_offset;
    s->angle_offset = angle_offset;
    Py_INCREF(keep);
    s->keep = keep;
    return (PyObject *)s;
}

static int Period_traverse(Period *s, visitproc visit, void *arg)
{
    Py_VISIT(s->keep);
    return 0;
}

static int Period_clear(Period *s)
{
    Py_CLEAR(s->keep);
    return 0;
}

static void Period_dealloc(Period *s)
{
    PyObject_GC_UnTrack(s);
    Period_clear(s);
    Py_TYPE(s)->tp_free((PyObject *)s);
}

static PyMethodDef Period_methods[] = {
    {"command", (PyCFunction)Period_command, METH_O,
     "command(action): the actor's drive for one period of action (0..3, or None to hold "
     "still), from the positions now; SoccerEpisode._command."},
    {"control", (PyCFunction)Period_control, METH_VARARGS,
     "control(action, px, py, bx, by, tx, ty, angle) -> (vx, vy, commanded angle): "
     "SoccerWorld._control for the actor at p, ball b, teammate t, the actor's angle now "
     "(metres, rad, m/s); touches no body."},
    {"advance", (PyCFunction)(void (*)(void))Period_advance, METH_FASTCALL,
     "advance(action, goal) -> (hit, substeps): command, then step until goal's predicate "
     "holds or the period ends; SoccerEpisode.advance for a space stepped before."},
    {"step", (PyCFunction)(void (*)(void))Period_step, METH_FASTCALL,
     "step(action, stop_on) -> (flags, substeps): command, then step the period, every "
     "goal predicate checked at every substep (bit i of flags: behavior i held at one), "
     "stopping where stop_on's holds (None: never); SoccerEpisode.step for a space stepped "
     "before."},
    {"state", (PyCFunction)Period_state, METH_NOARGS,
     "state() -> (d_b, d_g, d_r, theta_bg, theta_br) now; SoccerEpisode.state."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject PeriodType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "repro.worlds._soccer_period.Period",
    .tp_doc = "One soccer episode's control period in C (see the module docstring).",
    .tp_basicsize = sizeof(Period),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_new = Period_new,
    .tp_traverse = (traverseproc)Period_traverse,
    .tp_clear = (inquiry)Period_clear,
    .tp_dealloc = (destructor)Period_dealloc,
    .tp_methods = Period_methods,
};

static PyObject *module_wrap(PyObject *m, PyObject *arg)
{
    double a = PyFloat_AsDouble(arg);
    if (a == -1.0 && PyErr_Occurred())
        return NULL;
    return PyFloat_FromDouble(wrap(a));
}

static PyObject *module_steps(PyObject *m, PyObject *args)
{
    PyObject *space_obj, *step_obj;
    double dt;
    int n;
    if (!PyArg_ParseTuple(args, "OOdi", &space_obj, &step_obj, &dt, &n))
        return NULL;
    void *space = PyLong_AsVoidPtr(space_obj);
    space_step_fn step = (space_step_fn)PyLong_AsVoidPtr(step_obj);
    if (PyErr_Occurred())
        return NULL;
    if (!space || !step) {
        PyErr_SetString(PyExc_ValueError, "steps needs a space and cpSpaceStep's address");
        return NULL;
    }
    for (int i = 0; i < n; i++)
        step(space, dt);
    Py_RETURN_NONE;
}

static PyMethodDef module_methods[] = {
    {"wrap", module_wrap, METH_O,
     "wrap(a): the angle a wrapped to [-pi, pi), as soccer_control.wrap_angle."},
    {"steps", module_steps, METH_VARARGS,
     "steps(space, step, dt, n): call cpSpaceStep (address step) on the cpSpace at address "
     "space n times with dt seconds, no Python between substeps: the bare physics floor a "
     "benchmark compares against (fastpath.chipmunk_handles gives both addresses)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_soccer_period",
    "The soccer world's control period in C; see repro/worlds/_soccer_period.c.", -1,
    module_methods,
};

PyMODINIT_FUNC PyInit__soccer_period(void)
{
    if (pyfloat_init() < 0 || PyType_Ready(&PeriodType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m)
        return NULL;
    Py_INCREF(&PeriodType);
    if (PyModule_AddObject(m, "Period", (PyObject *)&PeriodType) < 0) {
        Py_DECREF(&PeriodType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
