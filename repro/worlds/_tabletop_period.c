/* The tabletop world's control period in C: the palm's servo target of TabletopEpisode._target
 * (its reach target with the detour round the other box, its pull target), the substep loop
 * of TabletopEpisode._period with its watched-box goal checks and its end-of-period speed
 * bound check, and TabletopEpisode.state.
 *
 * The grasp stays in Python: taking or releasing it adds or removes a pymunk joint, which the
 * episode does before calling in here (the period is told which box is held). The Python
 * code is the reference and stays in use wherever this module is not built or a fast path is
 * off; this file must give its doubles: every operation is the Python code's, in its order,
 * with Python's float semantics where C's differ (_pyfloat.h). */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>

#include "_pyfloat.h"

typedef struct { double x, y; } vec;  /* Chipmunk's cpVect, passed by value */
typedef void (*space_step_fn)(void *space, double dt);
typedef void (*set_position_fn)(void *body, vec v);

enum { REACH_RED, REACH_BLUE, PULL_TO_MAGENTA, PULL_TO_CYAN, N_ACTIONS };
enum { N_GOALS = 4 };

/* The world's numbers, in this order in the constructor's tuple (see tabletop.py). */
enum {
    C_PALM_RADIUS, C_TABLE_WIDTH, C_TABLE_DEPTH, C_BOX_HALF, C_AREA_HALF, C_MAGENTA_X,
    C_MAGENTA_Y, C_CYAN_X, C_CYAN_Y, C_WATCH, C_BOUND, C_DETOUR_MARGIN, C_PALM_SPEED,
    C_CONTROL_PERIOD, C_SERVO_RATE, C_DT, N_CONSTS
};

typedef struct {
    PyObject_HEAD
    double c[N_CONSTS];
    int substeps;
    void *space;
    char *palm, *red, *blue, *control;  /* cpBody addresses */
    Py_ssize_t pos_offset;
    space_step_fn step;
    set_position_fn set_position;
    PyObject *keep;  /* what owns the addresses above (the episode's space and bodies) */
} Period;

/* tabletop_geometry.box_dist: distance from p to the axis-aligned square of half-side h at b; 0 inside. */
static double box_dist(double px, double py, double bx, double by, double h)
{
    double dx = fabs(px - bx) - h;
    double dy = fabs(py - by) - h;
    if (dx <= 0.0)
        return dy > 0.0 ? dy : 0.0;
    if (dy <= 0.0)
        return dx;
    return hyp(dx, dy);
}

/* tabletop_geometry.hits: whether segment p-g crosses the open square of half-side e at o (Liang-Barsky). */
static int hits(double px, double py, double gx, double gy, double ox, double oy, double e)
{
    double dx = gx - px, dy = gy - py;
    double t0 = 0.0, t1 = 1.0;
    double qs[4][2] = {
        {-dx, px - (ox - e)}, {dx, (ox + e) - px}, {-dy, py - (oy - e)}, {dy, (oy + e) - py},
    };
    for (int i = 0; i < 4; i++) {
        double q = qs[i][0], s = qs[i][1];
        if (q == 0.0) {
            if (s <= 0.0)
                return 0;
        } else {
            double t = s / q;
            if (q < 0.0) {
                if (t > t0)
                    t0 = t;
            } else if (t < t1) {
                t1 = t;
            }
            if (t0 >= t1)
                return 0;
        }
    }
    return 1;
}

/* tabletop_geometry.detour: the shortest path p -> g round the square of half-side e at o, via one corner or
 * two adjacent ones, into path (p first); returns its number of points, 0 for none. */
static int detour(double px, double py, double gx, double gy, double ox, double oy, double e,
                  double path[4][2])
{
    static const double corners[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}};
    double pts[4][2];
    int from_p[4], to_g[4];
    for (int i = 0; i < 4; i++) {
        double sx = corners[i][0], sy = corners[i][1];
        double cx = ox + sx * e, cy = oy + sy * e;
        pts[i][0] = cx;
        pts[i][1] = cy;
        from_p[i] = !((px - cx) * sx < 0.0 && (py - cy) * sy < 0.0);
        to_g[i] = !((gx - cx) * sx < 0.0 && (gy - cy) * sy < 0.0);
    }
    int best = 0;
    double best_len = INFINITY;
    for (int i = 0; i < 4; i++) {
        if (!from_p[i])
            continue;
        double cx = pts[i][0], cy = pts[i][1];
        double a = hyp(cx - px, cy - py);
        if (to_g[i]) {
            double length = a + hyp(gx - cx, gy - cy);
            if (length < best_len) {
                best_len = length;
                best = 3;
                path[1][0] = cx;
                path[1][1] = cy;
                path[2][0] = gx;
                path[2][1] = gy;
            }
        }
        int js[2] = {(i + 1) % 4, (i + 3) % 4};
        for (int m = 0; m < 2; m++) {
            int j = js[m];
            if (!to_g[j])
                continue;
            double dx = pts[j][0], dy = pts[j][1];
            double length = a + 2.0 * e + hyp(gx - dx, gy - dy);
            if (length < best_len) {
                best_len = length;
                best = 4;
                path[1][0] = cx;
                path[1][1] = cy;
                path[2][0] = dx;
                path[2][1] = dy;
                path[3][0] = gx;
                path[3][1] = gy;
            }
        }
    }
    path[0][0] = px;
    path[0][1] = py;
    return best;
}

/* tabletop_geometry.along: the point distance along the polyline from its start (its end if shorter). */
static void along(double path[4][2], int n, double distance, double *x, double *y)
{
    for (int i = 0; i + 1 < n; i++) {
        double ax = path[i][0], ay = path[i][1], bx = path[i + 1][0], by = path[i + 1][1];
        double seg = hyp(bx - ax, by - ay);
        if (seg >= distance && seg > 0.0) {
            double k = distance / seg;
            *x = ax + k * (bx - ax);
            *y = ay + k * (by - ay);
            return;
        }
        distance -= seg;
    }
    *x = path[n - 1][0];
    *y = path[n - 1][1];
}

static double py_min3(double a, double b, double c)
{
    double m = a;
    if (b < m)
        m = b;
    if (c < m)
        m = c;
    return m;
}

/* _reach_target: the next point on the way to contact with the box at (bx, by). */
static void reach_target(const Period *s, double px, double py, double bx, double by,
                         double ox, double oy, double *tx, double *ty)
{
    const double *c = s->c;
    double h = c[C_BOX_HALF], r = c[C_PALM_RADIUS];
    double qx = py_min(py_max(px, bx - h), bx + h), qy = py_min(py_max(py, by - h), by + h);
    double ux = px - qx, uy = py - qy;
    double n = hyp(ux, uy);
    if (n < 1e-9) {
        ux = px - bx;
        uy = py - by;
        n = hyp(ux, uy);
        if (n == 0.0)
            n = 1.0;
    }
    double gx = qx + r * ux / n, gy = qy + r * uy / n;
    double e = h + r + c[C_DETOUR_MARGIN];
    e = py_min3(e, py_max(fabs(px - ox), fabs(py - oy)) - 1e-6,
                py_max(fabs(gx - ox), fabs(gy - oy)) - 1e-6);
    *tx = gx;
    *ty = gy;
    if (e <= h || !hits(px, py, gx, gy, ox, oy, e - 1e-7))
        return;
    double path[4][2];
    int m = detour(px, py, gx, gy, ox, oy, e, path);
    if (m == 0)
        return;
    double lookahead = c[C_PALM_SPEED] * (c[C_CONTROL_PERIOD] + 1.0 / c[C_SERVO_RATE]);
    along(path, m, lookahead, tx, ty);
}

/* _target for an action (-1: None) with the box grasp (0 red, 1 blue, -1 none) already
 * taken or released as _target would: where the palm servos to this period. */
static int target(const Period *s, long action, long grasp, double px, double py, double rx,
                  double ry, double bx, double by, double *ox, double *oy)
{
    const double *c = s->c;
    double tx, ty;
    if (action == -1) {
        *ox = px;
        *oy = py;
        return 0;
    }
    if (action == REACH_RED) {
        reach_target(s, px, py, rx, ry, bx, by, &tx, &ty);
    } else if (action == REACH_BLUE) {
        reach_target(s, px, py, bx, by, rx, ry, &tx, &ty);
    } else if (action == PULL_TO_MAGENTA || action == PULL_TO_CYAN) {
        double ax = action == PULL_TO_MAGENTA ? c[C_MAGENTA_X] : c[C_CYAN_X];
        double ay = action == PULL_TO_MAGENTA ? c[C_MAGENTA_Y] : c[C_CYAN_Y];
        if (grasp < 0) {
            tx = ax;
            ty = ay;
        } else {
            double gx = grasp == 0 ? rx : bx, gy = grasp == 0 ? ry : by;
            tx = ax + (px - gx);
            ty = ay + (py - gy);
        }
    } else {
        PyErr_Format(PyExc_ValueError, "tabletop: unknown action %ld (0..3)", action);
        return -1;
    }
    if (PyErr_Occurred())
        return -1;
    double r = c[C_PALM_RADIUS];
    *ox = py_min(py_max(tx, r), c[C_TABLE_WIDTH] - r);
    *oy = py_min(py_max(ty, r), c[C_TABLE_DEPTH] - r);
    return 0;
}

static const double *at(const char *body, Py_ssize_t offset)
{
    return (const double *)(body + offset);
}

static int near_area(double x, double y, double ax, double ay, double half)
{
    return fabs(x - ax) <= half && fabs(y - ay) <= half;
}

static PyObject *Period_target(Period *s, PyObject *args)
{
    long action, grasp;
    double px, py, rx, ry, bx, by, tx, ty;
    if (!PyArg_ParseTuple(args, "lldddddd", &action, &grasp, &px, &py, &rx, &ry, &bx, &by)
        || target(s, action, grasp, px, py, rx, ry, bx, by, &tx, &ty) < 0)
        return NULL;
    return Py_BuildValue("(dd)", tx, ty);
}

/* TabletopEpisode._period after its grasp step: returns (substeps, flag bits, 1 if a box
 * outran the speed bound this period else 0). */
static PyObject *Period_period(Period *s, PyObject *const *args, Py_ssize_t nargs)
{
    if (!s->space) {
        PyErr_SetString(PyExc_RuntimeError, "this Period has no episode (target only)");
        return NULL;
    }
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError,
                        "period(action, grasp, stop_on, check_red, check_blue) takes five "
                        "arguments");
        return NULL;
    }
    long action = args[0] == Py_None ? -1 : PyLong_AsLong(args[0]);
    if (action == -1 && PyErr_Occurred())
        return NULL;
    if (args[0] != Py_None && action == -1) {
        PyErr_SetString(PyExc_ValueError, "tabletop: unknown action -1 (0..3)");
        return NULL;
    }
    long grasp = PyLong_AsLong(args[1]);
    if (grasp == -1 && PyErr_Occurred())
        return NULL;
    long stop_on = -1;
    int stops = args[2] != Py_None;
    if (stops) {
        stop_on = PyLong_AsLong(args[2]);
        if (stop_on == -1 && PyErr_Occurred())
            return NULL;
        if (stop_on < -N_GOALS || stop_on >= N_GOALS) {
            PyErr_SetString(PyExc_IndexError, "tuple index out of range");
            return NULL;
        }
        if (stop_on < 0)  /* as Python indexes the flags */
            stop_on += N_GOALS;
    }
    int check_red = PyObject_IsTrue(args[3]), check_blue = PyObject_IsTrue(args[4]);
    if (check_red < 0 || check_blue < 0)
        return NULL;

    const double *c = s->c;
    const double *palm = at(s->palm, s->pos_offset), *red = at(s->red, s->pos_offset),
                 *blue = at(s->blue, s->pos_offset);
    double px = palm[0], py = palm[1];
    double rx = red[0], ry = red[1], bx = blue[0], by = blue[1];
    double r0x = rx, r0y = ry, b0x = bx, b0y = by;
    double tx, ty;
    if (target(s, action, grasp, px, py, rx, ry, bx, by, &tx, &ty) < 0)
        return NULL;
    vec v = {tx, ty};
    s->set_position(s->control, v);

    double mx = c[C_MAGENTA_X], my = c[C_MAGENTA_Y], cx = c[C_CYAN_X], cy = c[C_CYAN_Y];
    double w = c[C_WATCH], ha = c[C_AREA_HALF], dt = c[C_DT];
    int watch_r = near_area(rx, ry, mx, my, w) || near_area(rx, ry, cx, cy, w);
    int watch_b = near_area(bx, by, mx, my, w) || near_area(bx, by, cx, cy, w);
    int f[4] = {0, 0, 0, 0}, g[4] = {0, 0, 0, 0};
    int check_r = watch_r && check_red, check_b = watch_b && check_blue;
    int n = s->substeps, k;
    if (!(check_r || check_b)) {
        for (k = 0; k < n; k++)
            s->step(s->space, dt);
        k = n;
    } else {
        for (k = 1; k <= n; k++) {
            s->step(s->space, dt);
            if (check_r) {
                rx = red[0];
                ry = red[1];
                g[0] = near_area(rx, ry, mx, my, ha);
                g[1] = near_area(rx, ry, cx, cy, ha);
                f[0] = f[0] || g[0];
                f[1] = f[1] || g[1];
            }
            if (check_b) {
                bx = blue[0];
                by = blue[1];
                g[2] = near_area(bx, by, mx, my, ha);
                g[3] = near_area(bx, by, cx, cy, ha);
                f[2] = f[2] || g[2];
                f[3] = f[3] || g[3];
            }
            if (stops && g[stop_on])
                break;
        }
        if (k > n)
            k = n;
    }
    double limit = c[C_BOUND] * (double)k * dt + 1e-9;
    int violated = 0;
    for (int i = 0; i < 2; i++) {
        int watched = i == 0 ? watch_r : watch_b;
        if (watched)
            continue;
        const double *now = i == 0 ? red : blue;
        double x0 = i == 0 ? r0x : b0x, y0 = i == 0 ? r0y : b0y;
        double x1 = now[0], y1 = now[1];
        double moved = hyp(x1 - x0, y1 - y0);
        if (PyErr_Occurred())
            return NULL;
        if (moved > limit) {
            violated += 1;
            int in_m = near_area(x1, y1, mx, my, ha), in_c = near_area(x1, y1, cx, cy, ha);
            f[2 * i] = f[2 * i] || in_m;
            f[2 * i + 1] = f[2 * i + 1] || in_c;
        }
    }
    int bits = f[0] | f[1] << 1 | f[2] << 2 | f[3] << 3;
    return Py_BuildValue("(iii)", k, bits, violated);
}

static PyObject *Period_state(Period *s, PyObject *Py_UNUSED(ignored))
{
    if (!s->space) {
        PyErr_SetString(PyExc_RuntimeError, "this Period has no episode (target only)");
        return NULL;
    }
    const double *c = s->c;
    const double *palm = at(s->palm, s->pos_offset), *red = at(s->red, s->pos_offset),
                 *blue = at(s->blue, s->pos_offset);
    double px = palm[0], py = palm[1], h = c[C_BOX_HALF];
    double d_red = box_dist(px, py, red[0], red[1], h);
    double d_blue = box_dist(px, py, blue[0], blue[1], h);
    double d_m = hyp(px - c[C_MAGENTA_X], py - c[C_MAGENTA_Y]);
    double d_c = hyp(px - c[C_CYAN_X], py - c[C_CYAN_Y]);
    if (PyErr_Occurred())
        return NULL;
    return Py_BuildValue("(dddd)", d_red, d_blue, d_m, d_c);
}

static PyObject *Period_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    PyObject *consts, *ptrs, *keep;
    int substeps;
    Py_ssize_t pos_offset;
    static char *names[] = {"consts", "substeps", "addresses", "pos_offset", "keep", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!iO!nO", names, &PyTuple_Type, &consts,
                                     &substeps, &PyTuple_Type, &ptrs, &pos_offset, &keep))
        return NULL;
    if (PyTuple_GET_SIZE(consts) != N_CONSTS || PyTuple_GET_SIZE(ptrs) != 7 || substeps < 1) {
        PyErr_Format(PyExc_ValueError,
                     "Period needs %d numbers, 7 addresses and at least one substep",
                     N_CONSTS);
        return NULL;
    }
    Period *s = (Period *)type->tp_alloc(type, 0);
    if (!s)
        return NULL;
    for (int i = 0; i < N_CONSTS; i++)
        s->c[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(consts, i));
    void *a[7];
    for (int i = 0; i < 7; i++)
        a[i] = PyLong_AsVoidPtr(PyTuple_GET_ITEM(ptrs, i));
    if (PyErr_Occurred()) {
        Py_DECREF(s);
        return NULL;
    }
    s->substeps = substeps;
    s->space = a[0];
    s->palm = a[1];
    s->red = a[2];
    s->blue = a[3];
    s->control = a[4];
    s->step = (space_step_fn)a[5];
    s->set_position = (set_position_fn)a[6];
    s->pos_offset = pos_offset;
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
    {"target", (PyCFunction)Period_target, METH_VARARGS,
     "target(action, grasp, px, py, rx, ry, bx, by) -> (x, y): TabletopEpisode._target for "
     "the palm at p, the boxes at r and b, the grasped box (0 red, 1 blue, -1 none) already "
     "taken or released; action -1 is None. Metres; touches no body."},
    {"period", (PyCFunction)(void (*)(void))Period_period, METH_FASTCALL,
     "period(action, grasp, stop_on, check_red, check_blue) -> (substeps, flag bits, "
     "violations): TabletopEpisode._period after its grasp step, for a space stepped before."},
    {"state", (PyCFunction)Period_state, METH_NOARGS,
     "state() -> (d_red, d_blue, d_magenta, d_cyan) now; TabletopEpisode.state."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject PeriodType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "repro.worlds._tabletop_period.Period",
    .tp_doc = "One tabletop episode's control period in C (see the module docstring).",
    .tp_basicsize = sizeof(Period),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_new = Period_new,
    .tp_traverse = (traverseproc)Period_traverse,
    .tp_clear = (inquiry)Period_clear,
    .tp_dealloc = (destructor)Period_dealloc,
    .tp_methods = Period_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_tabletop_period",
    "The tabletop world's control period in C; see repro/worlds/_tabletop_period.c.", -1,
    NULL,
};

PyMODINIT_FUNC PyInit__tabletop_period(void)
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
