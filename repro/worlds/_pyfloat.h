/* Python's float semantics in C, for the compiled periods (_soccer_period.c,
 * _tabletop_period.c), which must give the doubles of the Python code they mirror. Built
 * with -ffp-contract=off and no fast-math, so that each C operation rounds once, as
 * Python's do; beyond that:
 *   - math.cos, sin, atan2, asin, acos and sqrt are the C library's, as in CPython;
 *   - x ** 2 is pow(x, 2.0), as CPython's float power calls it;
 *   - math.hypot is called through Python itself (hyp): CPython computes it with its own
 *     algorithm, not the C library's hypot, and that algorithm differs between versions;
 *   - a % b is CPython's float remainder (py_mod: fmod, then the divisor's sign);
 *   - min(a, b) and max(a, b) are Python's (py_min, py_max: the first argument unless the
 *     second is strictly smaller or larger), which matters for signed zeros. */

#ifndef REPRO_PYFLOAT_H
#define REPRO_PYFLOAT_H

#include <Python.h>
#include <math.h>

static PyObject *py_hypot;  /* math.hypot */

/* math.hypot(x, y); on failure NAN with the Python error set (the caller checks). */
static inline double hyp(double x, double y)
{
    PyObject *args[2] = {PyFloat_FromDouble(x), PyFloat_FromDouble(y)};
    double r = NAN;
    if (args[0] && args[1]) {
        PyObject *res = PyObject_Vectorcall(py_hypot, args, 2, NULL);
        if (res) {
            r = PyFloat_AsDouble(res);
            Py_DECREF(res);
        }
    }
    Py_XDECREF(args[0]);
    Py_XDECREF(args[1]);
    return r;
}

static inline double py_min(double a, double b) { return b < a ? b : a; }
static inline double py_max(double a, double b) { return b > a ? b : a; }

static inline double py_mod(double x, double w)
{
    double m = fmod(x, w);
    if (m != 0.0) {
        if ((w < 0.0) != (m < 0.0))
            m += w;
    } else {
        m = copysign(0.0, w);
    }
    return m;
}

/* Call once from the module's init: looks up math.hypot. */
static inline int pyfloat_init(void)
{
    PyObject *math = PyImport_ImportModule("math");
    if (!math)
        return -1;
    py_hypot = PyObject_GetAttrString(math, "hypot");
    Py_DECREF(math);
    return py_hypot ? 0 : -1;
}

#endif
