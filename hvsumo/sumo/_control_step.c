/* The controller's arithmetic of one step, in C: hvsumo.sumo.control_kernel.control_step.
 *
 * For each truck: the equations of hvsumo.braking.drive_step (the full-throttle and the
 * coasting step of hvsumo.dynamics.step_speed, the cap, the brakes' power and its split of
 * hvsumo.braking.brake_split) and the controller's desired speed (the crawl-speed table, read
 * linearly), in the order of operations of those numpy functions, which stay the documented
 * model (tests/test_control_kernel.py holds this to them). SI units throughout: speeds [m/s],
 * slopes [deg], powers [kW] out.
 *
 * The arrays come as buffers (numpy arrays, C-contiguous): float64 ("d") and bool ("?"); the
 * outputs are filled in place. control_kernel.control_step allocates them and documents the
 * arguments.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

/* the columns of control_kernel.COLUMNS, in that order */
enum {
    K_POWER, K_TRACTION, K_DRAG, K_ROLLING, C2_PER_MS, C3, K_GRADE, EFFECTIVE_MASS_KG,
    ENGINE_BRAKE_W, TRACTION_LIMIT_N, MAX_SPEED, TABLE_ROW, N_COLUMNS
};

/* Python's min and max: the first argument unless the second is smaller (larger) */
static inline double min2(double a, double b) { return b < a ? b : a; }
static inline double max2(double a, double b) { return b > a ? b : a; }

/* a [m/s^2] of truck row k at speed v (AccelerationCoefficients.acceleration); traction 0:
 * coasting, no tractive force (AccelerationCoefficients.coasting) */
static inline double acceleration(const double *k, double v, double cos_, double sin_,
                                  int traction, double tiny_speed)
{
    double pull = traction ? min2(k[K_POWER] / max2(v, tiny_speed), k[K_TRACTION]) : 0.0;
    return pull - k[K_DRAG] * v * v - cos_ * (k[K_ROLLING] * (k[C2_PER_MS] * v + k[C3]))
           - sin_ * k[K_GRADE];
}

/* v1 [m/s] of hvsumo.dynamics.step_speed: predictor at v0, corrector at (v0 + v1)/2 */
static inline double step_speed(const double *k, double v0, double cos_, double sin_,
                                int traction, double step_s, int ballistic, double tiny_speed)
{
    double v1 = v0;
    for (int mean = 0; mean < 2; mean++) {
        double a = acceleration(k, mean ? 0.5 * (v0 + v1) : v0, cos_, sin_, traction,
                                tiny_speed);
        if (ballistic) {
            v1 = max2(v0 + a * step_s, 0.0);
        } else {
            double a_dt = a * step_s;
            v1 = a_dt + sqrt(a_dt * a_dt + v0 * v0);
        }
    }
    return v1;
}

/* a C-contiguous buffer of n items of *format* ("d" float64, "?" bool), or -1 with an error */
static int take(PyObject *obj, Py_buffer *view, int writable, const char *format,
                Py_ssize_t n, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0)
        return -1;
    Py_ssize_t itemsize = format[0] == 'd' ? 8 : 1;
    if (view->format == NULL || strcmp(view->format, format) != 0
            || view->itemsize != itemsize || (n >= 0 && view->len != n * itemsize)) {
        const char *got = view->format ? view->format : "B";
        if (n >= 0)
            PyErr_Format(PyExc_ValueError, "control_step: %s: expected %zd items of format "
                         "'%s', got %zd bytes of format '%s'", name, n, format, view->len, got);
        else
            PyErr_Format(PyExc_ValueError, "control_step: %s: expected items of format '%s', "
                         "got format '%s'", name, format, got);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

#define N_BUFFERS 13

static PyObject *control_step(PyObject *Py_UNUSED(self), PyObject *args)
{
    PyObject *obj[N_BUFFERS];
    double descent_speed, step_s, max_deceleration, held_back_tolerance, grade_0, grade_step,
        desired_speed_step, tiny_speed;
    int ballistic;
    Py_ssize_t n_grades;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOOOOdddpddddnd", &obj[0], &obj[1], &obj[2], &obj[3],
                          &obj[4], &obj[5], &obj[6], &obj[7], &obj[8], &obj[9], &obj[10],
                          &obj[11], &obj[12], &tiny_speed, &descent_speed, &step_s, &ballistic,
                          &max_deceleration, &held_back_tolerance, &grade_0, &grade_step,
                          &n_grades, &desired_speed_step))
        return NULL;
    static const char *names[N_BUFFERS] = {
        "speed", "slope_deg", "trucks", "command", "desired", "crawl_table", "v_next",
        "full_throttle", "held_back", "retell", "command_changed", "engine_kw", "service_kw"};
    static const char *formats[N_BUFFERS] = {"d", "d", "d", "d", "d", "d", "d", "?", "?", "?",
                                             "?", "d", "d"};
    static const int writable[N_BUFFERS] = {0, 0, 0, 0, 1, 0, 1, 1, 1, 1, 1, 1, 1};
    Py_buffer view[N_BUFFERS];
    int taken = 0;
    Py_ssize_t n = -1;
    for (; taken < N_BUFFERS; taken++) {
        Py_ssize_t items = n;
        if (taken == 2)
            items = n * N_COLUMNS;
        else if (taken == 5)
            items = -1;  /* the crawl-speed table: checked below */
        if (take(obj[taken], &view[taken], writable[taken], formats[taken], items,
                 names[taken]) < 0)
            goto done;
        if (taken == 0)
            n = view[0].len / 8;
    }
    const double *speed = view[0].buf, *slope_deg = view[1].buf, *trucks = view[2].buf,
                 *command = view[3].buf, *crawl_table = view[5].buf;
    double *desired = view[4].buf, *v_next = view[6].buf, *engine_kw = view[11].buf,
           *service_kw = view[12].buf;
    char *full_throttle = view[7].buf, *held_back = view[8].buf, *retell = view[9].buf,
         *command_changed = view[10].buf;
    Py_ssize_t table_items = view[5].len / 8;
    for (Py_ssize_t i = 0; i < n; i++) {  /* every truck's table row in the table */
        double row = trucks[i * N_COLUMNS + TABLE_ROW];
        if (!(row >= 0 && row + n_grades < table_items)) {
            PyErr_Format(PyExc_ValueError, "control_step: truck %zd: its crawl-speed table "
                         "row starts outside the table of %zd speeds", i, table_items);
            goto done;
        }
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        const double *k = trucks + i * N_COLUMNS;
        double v0 = speed[i];
        double g = tan(slope_deg[i] * (M_PI / 180.0));
        double hyp = sqrt(1.0 + g * g);
        double cos_ = 1.0 / hyp, sin_ = g / hyp;
        double target = g < 0 ? descent_speed : INFINITY;
        double cap = min2(k[MAX_SPEED], target);
        double v_full = step_speed(k, v0, cos_, sin_, 1, step_s, ballistic, tiny_speed);
        double v_coast = step_speed(k, v0, cos_, sin_, 0, step_s, ballistic, tiny_speed);
        double allowed = max2(cap, v0 - max_deceleration * step_s);
        if (!(g < 0))
            allowed = max2(allowed, v_coast);
        double v1 = min2(max2(v_coast, min2(v_full, cap)), allowed);
        engine_kw[i] = 0.0;
        service_kw[i] = 0.0;
        if (v_coast > allowed) {  /* braking: what the step's energy balance leaves to the brakes */
            double moved = ballistic ? 0.5 * (v0 + v1) : v1;
            double a_coast = acceleration(k, 0.5 * (v0 + v1), cos_, sin_, 0, tiny_speed);
            double power = max2(k[EFFECTIVE_MASS_KG]
                                * (a_coast * moved - (v1 * v1 - v0 * v0) / (2.0 * step_s)), 0.0);
            double force = max2(power / max2(moved, tiny_speed), 0.0);
            double engine_force = min2(force, min2(k[ENGINE_BRAKE_W] / max2(moved, tiny_speed),
                                                   k[TRACTION_LIMIT_N]));
            double engine = min2(engine_force * moved, power);
            engine_kw[i] = engine / 1e3;
            service_kw[i] = (power - engine) / 1e3;
        }
        v_next[i] = v1;
        full_throttle[i] = v_full < cap;
        held_back[i] = v0 < command[i] - held_back_tolerance;
        command_changed[i] = v1 != command[i];
        /* the desired speed: the crawl speed on this grade (at most the limiter), at most the
         * target, at least the command */
        double position = min2(max2((g - grade_0) / grade_step, 0.0), (double)(n_grades - 1));
        Py_ssize_t low = (Py_ssize_t)position;
        double w = position - low;
        Py_ssize_t at = (Py_ssize_t)k[TABLE_ROW] + low;
        double crawl = (1 - w) * crawl_table[at] + w * crawl_table[at + 1];
        double wanted = max2(v1, min2(crawl, target));
        retell[i] = fabs(wanted - desired[i]) > desired_speed_step || v1 > desired[i];
        if (retell[i])
            desired[i] = wanted;
    }
done:
    for (int j = 0; j < taken; j++)
        PyBuffer_Release(&view[j]);
    if (PyErr_Occurred())
        return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"control_step", control_step, METH_VARARGS,
     "One step of the controller's arithmetic (see hvsumo.sumo.control_kernel.control_step)."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_control_step",
    .m_doc = "hvsumo.sumo.control_kernel's step, in C.",
    .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__control_step(void) { return PyModule_Create(&module); }
