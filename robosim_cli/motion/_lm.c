/* One start of robosim's inverse-kinematics search, compiled: the loop of
 * motion/ik.py's IkSolver (see its docstring) for a tree robot's frame.
 *
 *   start(model, ints, target, x, best, budget, best_e2) -> (status, iterations, e2, best_e2)
 *
 * model (float64) and ints (int64) describe the chain (motion/ik_kernel.py packs them,
 * and documents the layout); target is the 4 x 4 pose asked for, row-major; x (n,) the
 * start, overwritten with the last point; best (n,) the best point seen so far, kept
 * unless a point beats best_e2. The loop is the Python one's, step for step:
 * Levenberg-Marquardt with Sugihara's damping, the step cut to STEP_MAX, limits (a
 * revolute joint spanning a turn turns the other way; a joint held at a limit the step
 * pushes outwards is left out of a second solve; anything else is clamped), and it
 * ends when the frame is within the tolerances (status 1), the error stalls or the
 * start is as long as a start may be (status 2), or the budget of iterations is spent
 * (status 3). Restarts, their random draws and the final check by Pinocchio stay in
 * Python.
 *
 * The chain's pose is computed here by the joints' placements (as Pinocchio's model
 * holds them) and their motion, and the error and Jacobian as Pinocchio's log6 and
 * LOCAL frame Jacobian give them (LOCAL_WORLD_ALIGNED's linear rows for position
 * only), to rounding.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#define MAXJ 64 /* joints on a chain, unknowns */

enum { K_FIXED = 0, K_REVOLUTE = 1, K_PRISMATIC = 2 };
/* model layout (doubles): header, then per joint JW doubles, then the frame's 12 */
enum {
    H_DAMP_W, H_DAMP_FLOOR, H_STEP_MAX, H_KEEP, H_TOL2, H_ATOL2, H_CLOSE2, H_ROT_W, H_TURN,
    H_SIZE
};
#define JW 17 /* R (9, row-major), p (3), axis (3), factor, offset */
/* ints layout: m, n, position_only, window, start_iterations, then per joint kind and
 * src (its unknown), then per unknown wide (0/1); the limits are in model, after the
 * frame: lower (n), upper (n) */
enum { I_M, I_N, I_POS_ONLY, I_WINDOW, I_START_ITERS, I_SIZE };

typedef struct {
    int m, n, pos_only, window, start_iters;
    const double *hdr, *joints, *frame, *lower, *upper;
    const long long *kind, *src, *wide;
    const double *target; /* 16, row-major */
} Chain;

/* c = a b for 3 x 3 row-major */
static void mat_mul(const double *a, const double *b, double *c) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mat_vec(const double *a, const double *v, double *out) {
    for (int i = 0; i < 3; i++) out[i] = a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2];
}

static void mat_t_vec(const double *a, const double *v, double *out) {
    for (int i = 0; i < 3; i++) out[i] = a[i] * v[0] + a[3 + i] * v[1] + a[6 + i] * v[2];
}

static void cross(const double *a, const double *b, double *c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Rodrigues: the rotation by angle t about the unit axis a */
static void axis_rotation(const double *a, double t, double *r) {
    double s = sin(t), c = cos(t), v = 1 - c;
    double x = a[0], y = a[1], z = a[2];
    r[0] = c + x * x * v;     r[1] = x * y * v - z * s; r[2] = x * z * v + y * s;
    r[3] = y * x * v + z * s; r[4] = c + y * y * v;     r[5] = y * z * v - x * s;
    r[6] = z * x * v - y * s; r[7] = z * y * v + x * s; r[8] = c + z * z * v;
}

/* log3 of a rotation, as Pinocchio's: the angle-axis vector, with theta in [0, pi] */
static void log3(const double *r, double *w) {
    double tr = r[0] + r[4] + r[8];
    double c = 0.5 * (tr - 1);
    if (c > 1) c = 1;
    if (c < -1) c = -1;
    double theta = acos(c);
    double vx = r[7] - r[5], vy = r[2] - r[6], vz = r[3] - r[1];
    if (theta < 1e-4) { /* sin(theta) ~ theta: 0.5 (1 + theta^2 / 6) vee(R - R^T) */
        double k = 0.5 * (1 + theta * theta / 6);
        w[0] = k * vx; w[1] = k * vy; w[2] = k * vz;
        return;
    }
    if (theta > M_PI - 1e-3) { /* near a half turn: the axis from the diagonal */
        double cphi = cos(theta), beta = theta * theta / (1 - cphi);
        double d[3] = {r[0], r[4], r[8]};
        double vee[3] = {vx, vy, vz};
        for (int i = 0; i < 3; i++) {
            double t = beta * (d[i] - cphi);
            double a = t > 0 ? sqrt(t) : 0;
            w[i] = vee[i] >= 0 ? a : -a;
        }
        /* the signs from the off-diagonals when vee is ~0 (an exact half turn) */
        double n2 = vx * vx + vy * vy + vz * vz;
        if (n2 < 1e-12) {
            int k = (fabs(w[0]) >= fabs(w[1]) && fabs(w[0]) >= fabs(w[2])) ? 0
                    : (fabs(w[1]) >= fabs(w[2]) ? 1 : 2);
            double off[3][3] = {{0, r[1] + r[3], r[2] + r[6]},
                                {r[1] + r[3], 0, r[5] + r[7]},
                                {r[2] + r[6], r[5] + r[7], 0}};
            w[k] = fabs(w[k]);
            for (int i = 0; i < 3; i++)
                if (i != k) w[i] = off[k][i] >= 0 ? fabs(w[i]) : -fabs(w[i]);
        }
        return;
    }
    double k = theta / (2 * sin(theta));
    w[0] = k * vx; w[1] = k * vy; w[2] = k * vz;
}

/* log6 of (R, p), as Pinocchio's: (v, w) with w = log3(R) and v = V(w)^-1 p */
static void log6(const double *r, const double *p, double *out) {
    double w[3];
    log3(r, w);
    double t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    double theta = sqrt(t2);
    double alpha, beta;
    if (t2 < 1e-8) {
        alpha = 1 - t2 / 12 - t2 * t2 / 720;
        beta = 1.0 / 12 + t2 / 720 + t2 * t2 / 30240;
    } else {
        double st = sin(theta), ct = cos(theta);
        alpha = theta * st / (2 * (1 - ct));
        beta = 1 / t2 - st / (2 * theta * (1 - ct));
    }
    double wp[3];
    cross(w, p, wp);
    double wdp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
    for (int i = 0; i < 3; i++) out[i] = alpha * p[i] - 0.5 * wp[i] + beta * wdp * w[i];
    out[3] = w[0]; out[4] = w[1]; out[5] = w[2];
}

/* At x: the error e (rows), the Jacobian jac (rows x n, row-major) in the unknowns, and
 * |e|^2; *done when within the tolerances. */
static double evaluate(const Chain *c, const double *x, double *e, double *jac, int *done) {
    double rw[MAXJ][9], pw[MAXJ][3], zw[MAXJ][3];
    double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p[3] = {0, 0, 0}, tmp[9], v[3];
    for (int j = 0; j < c->m; j++) {
        const double *jm = c->joints + JW * j;
        /* placement: p += R p_j, R = R R_j */
        mat_vec(r, jm + 9, v);
        p[0] += v[0]; p[1] += v[1]; p[2] += v[2];
        mat_mul(r, jm, tmp);
        memcpy(r, tmp, sizeof tmp);
        int kind = (int)c->kind[j];
        double value = 0;
        if (kind != K_FIXED) value = jm[15] * x[c->src[j]] + jm[16];
        mat_vec(r, jm + 12, zw[j]); /* the world axis (motion about it leaves it) */
        if (kind == K_REVOLUTE) {
            double rot[9];
            axis_rotation(jm + 12, value, rot);
            mat_mul(r, rot, tmp);
            memcpy(r, tmp, sizeof tmp);
        } else if (kind == K_PRISMATIC) {
            p[0] += zw[j][0] * value; p[1] += zw[j][1] * value; p[2] += zw[j][2] * value;
        }
        memcpy(rw[j], r, sizeof r);
        memcpy(pw[j], p, sizeof p);
    }
    /* the frame */
    const double *f = c->frame;
    mat_vec(r, f + 9, v);
    double pe[3] = {p[0] + v[0], p[1] + v[1], p[2] + v[2]}, re[9];
    mat_mul(r, f, re);
    int n = c->n, rows = c->pos_only ? 3 : 6;
    memset(jac, 0, sizeof(double) * rows * n);
    const double *h = c->hdr, *t = c->target;
    double e2;
    if (c->pos_only) {
        e[0] = t[3] - pe[0]; e[1] = t[7] - pe[1]; e[2] = t[11] - pe[2];
        e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        *done = e2 <= h[H_TOL2];
    } else {
        /* err = pose^-1 target: R_e^T R_t, R_e^T (p_t - p_e) */
        double rt[9] = {t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]};
        double d[3] = {t[3] - pe[0], t[7] - pe[1], t[11] - pe[2]}, rerr[9], perr[3];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                rerr[3 * i + k] = re[i] * rt[k] + re[3 + i] * rt[3 + k] + re[6 + i] * rt[6 + k];
        mat_t_vec(re, d, perr);
        log6(rerr, perr, e);
        double w = h[H_ROT_W];
        e[3] *= w; e[4] *= w; e[5] *= w;
        e2 = 0;
        for (int i = 0; i < 6; i++) e2 += e[i] * e[i];
        *done = 0;
        if (e2 <= h[H_CLOSE2]) {
            double a2 = e[3] * e[3] + e[4] * e[4] + e[5] * e[5];
            *done = perr[0] * perr[0] + perr[1] * perr[1] + perr[2] * perr[2] <= h[H_TOL2] &&
                    a2 <= h[H_ATOL2];
        }
    }
    for (int j = 0; j < c->m; j++) {
        int kind = (int)c->kind[j];
        if (kind == K_FIXED) continue;
        double lin[3], ang[3] = {0, 0, 0};
        if (kind == K_REVOLUTE) {
            double arm[3] = {pe[0] - pw[j][0], pe[1] - pw[j][1], pe[2] - pw[j][2]};
            cross(zw[j], arm, lin);
            memcpy(ang, zw[j], sizeof ang);
        } else {
            memcpy(lin, zw[j], sizeof lin);
        }
        double col[6];
        if (c->pos_only) {
            memcpy(col, lin, sizeof lin);
        } else { /* LOCAL: both parts in the frame's axes, the angular ones weighted */
            mat_t_vec(re, lin, col);
            mat_t_vec(re, ang, col + 3);
            col[3] *= h[H_ROT_W]; col[4] *= h[H_ROT_W]; col[5] *= h[H_ROT_W];
        }
        int k = (int)c->src[j];
        double factor = c->joints[JW * j + 15];
        for (int i = 0; i < rows; i++) jac[i * n + k] += factor * col[i];
    }
    return e2;
}

/* Cholesky solve of the SPD system a x = b (size s, a overwritten); 0 when not SPD */
static int spd_solve(double *a, double *b, int s) {
    for (int j = 0; j < s; j++) {
        double d = a[j * s + j];
        for (int k = 0; k < j; k++) d -= a[j * s + k] * a[j * s + k];
        if (!(d > 0)) return 0;
        d = sqrt(d);
        a[j * s + j] = d;
        for (int i = j + 1; i < s; i++) {
            double v = a[i * s + j];
            for (int k = 0; k < j; k++) v -= a[i * s + k] * a[j * s + k];
            a[i * s + j] = v / d;
        }
    }
    for (int i = 0; i < s; i++) {
        double v = b[i];
        for (int k = 0; k < i; k++) v -= a[i * s + k] * b[k];
        b[i] = v / a[i * s + i];
    }
    for (int i = s - 1; i >= 0; i--) {
        double v = b[i];
        for (int k = i + 1; k < s; k++) v -= a[k * s + i] * b[k];
        b[i] = v / a[i * s + i];
    }
    return 1;
}

/* The damped step dx = J^T (J J^T + lam I)^-1 e (or its n x n form), the columns where
 * use[k] is 0 left out, cut to STEP_MAX; no step when it is not a number. */
static void damped_step(const Chain *c, const double *jac, const double *e, double lam,
                        const int *use, double *dx) {
    int n = c->n, rows = c->pos_only ? 3 : 6;
    double a[MAXJ * MAXJ], b[MAXJ];
    if (n <= rows) {
        for (int i = 0; i < n; i++) {
            for (int k = 0; k <= i; k++) {
                double s = 0;
                if (use[i] && use[k])
                    for (int r = 0; r < rows; r++) s += jac[r * n + i] * jac[r * n + k];
                a[i * n + k] = a[k * n + i] = s;
            }
            a[i * n + i] += lam;
            double s = 0;
            if (use[i])
                for (int r = 0; r < rows; r++) s += jac[r * n + i] * e[r];
            b[i] = s;
        }
        if (!spd_solve(a, b, n)) { memset(dx, 0, sizeof(double) * n); return; }
        memcpy(dx, b, sizeof(double) * n);
    } else {
        for (int i = 0; i < rows; i++) {
            for (int k = 0; k <= i; k++) {
                double s = 0;
                for (int q = 0; q < n; q++)
                    if (use[q]) s += jac[i * n + q] * jac[k * n + q];
                a[i * rows + k] = a[k * rows + i] = s;
            }
            a[i * rows + i] += lam;
            b[i] = e[i];
        }
        if (!spd_solve(a, b, rows)) { memset(dx, 0, sizeof(double) * n); return; }
        for (int q = 0; q < n; q++) {
            double s = 0;
            if (use[q])
                for (int r = 0; r < rows; r++) s += jac[r * n + q] * b[r];
            dx[q] = s;
        }
    }
    double l2 = 0;
    for (int q = 0; q < n; q++) l2 += dx[q] * dx[q];
    double smax = c->hdr[H_STEP_MAX];
    if (!isfinite(l2)) { memset(dx, 0, sizeof(double) * n); return; }
    if (l2 > smax * smax) {
        double k = smax / sqrt(l2);
        for (int q = 0; q < n; q++) dx[q] *= k;
    }
}

static double clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* x_new = x + step, put back within the limits (see the file's comment) */
static void step_within(const Chain *c, double *x, const double *jac, const double *e,
                        double lam) {
    int n = c->n, all[MAXJ], free_[MAXJ], cut = 0;
    double dx[MAXJ], xn[MAXJ], cl[MAXJ];
    for (int q = 0; q < n; q++) all[q] = 1;
    damped_step(c, jac, e, lam, all, dx);
    for (int q = 0; q < n; q++) {
        xn[q] = x[q] + dx[q];
        cl[q] = clip(xn[q], c->lower[q], c->upper[q]);
        cut |= cl[q] != xn[q];
    }
    if (!cut) { memcpy(x, xn, sizeof(double) * n); return; }
    int any_wide = 0;
    for (int q = 0; q < n; q++) any_wide |= (int)c->wide[q];
    if (any_wide) {
        double turn = c->hdr[H_TURN];
        cut = 0;
        for (int q = 0; q < n; q++) {
            if (c->wide[q]) {
                double sg = cl[q] > xn[q] ? 1.0 : (cl[q] < xn[q] ? -1.0 : 0.0);
                xn[q] += turn * sg;
            }
            cl[q] = clip(xn[q], c->lower[q], c->upper[q]);
            cut |= cl[q] != xn[q];
        }
        if (!cut) { memcpy(x, cl, sizeof(double) * n); return; }
    }
    int held = 0;
    for (int q = 0; q < n; q++) {
        free_[q] = (cl[q] != x[q]) || (cl[q] == xn[q]);
        held |= !free_[q];
    }
    if (!held) { memcpy(x, cl, sizeof(double) * n); return; }
    damped_step(c, jac, e, lam, free_, dx);
    for (int q = 0; q < n; q++) x[q] = clip(x[q] + dx[q], c->lower[q], c->upper[q]);
}

static int run(const Chain *c, double *x, double *best, double *best_e2, long budget,
               long *iterations, double *e2_out) {
    int n = c->n, done;
    double e[6], jac[6 * MAXJ];
    double hist_buf[1024];
    double *hist = hist_buf;
    long cap = c->start_iters + 1 < 1024 ? c->start_iters + 1 : 1024;
    double e2 = evaluate(c, x, e, jac, &done);
    if (e2 < *best_e2 || done) { memcpy(best, x, sizeof(double) * n); *best_e2 = e2; }
    long it = 0;
    int status = done ? 1 : 3;
    hist[0] = e2;
    const double *h = c->hdr;
    while (!done && it < budget) {
        it++;
        double lam = h[H_DAMP_W] * e2 + h[H_DAMP_FLOOR];
        step_within(c, x, jac, e, lam);
        e2 = evaluate(c, x, e, jac, &done);
        if (it < cap) hist[it] = e2;
        if (e2 < *best_e2 || done) { memcpy(best, x, sizeof(double) * n); *best_e2 = e2; }
        if (done) { status = 1; break; }
        if ((it >= c->window && it - c->window < cap && e2 > h[H_KEEP] * hist[it - c->window]) ||
            it >= c->start_iters) {
            status = 2;
            break;
        }
    }
    *iterations = it;
    *e2_out = e2;
    return status;
}

static PyObject *py_start(PyObject *self, PyObject *args) {
    Py_buffer mb, ib, tb, xb, bb;
    long budget;
    double best_e2;
    if (!PyArg_ParseTuple(args, "y*y*y*w*w*ld", &mb, &ib, &tb, &xb, &bb, &budget, &best_e2))
        return NULL;
    PyObject *result = NULL;
    const long long *ints = ib.buf;
    Chain c;
    c.m = (int)ints[I_M];
    c.n = (int)ints[I_N];
    if (c.m > MAXJ || c.n > MAXJ || c.n < 1 || (size_t)xb.len != sizeof(double) * c.n ||
        (size_t)bb.len != sizeof(double) * c.n || tb.len != 16 * (Py_ssize_t)sizeof(double) ||
        (size_t)mb.len != sizeof(double) * (H_SIZE + JW * c.m + 12 + 2 * c.n) ||
        (size_t)ib.len != sizeof(long long) * (I_SIZE + 2 * c.m + c.n)) {
        PyErr_SetString(PyExc_ValueError, "_lm.start: arrays do not match the chain's sizes");
        goto out;
    }
    c.pos_only = (int)ints[I_POS_ONLY];
    c.window = (int)ints[I_WINDOW];
    c.start_iters = (int)ints[I_START_ITERS];
    c.kind = ints + I_SIZE;
    c.src = c.kind + c.m;
    c.wide = c.src + c.m;
    c.hdr = mb.buf;
    c.joints = c.hdr + H_SIZE;
    c.frame = c.joints + JW * c.m;
    c.lower = c.frame + 12;
    c.upper = c.lower + c.n;
    c.target = tb.buf;
    long iterations;
    double e2;
    int status = run(&c, xb.buf, bb.buf, &best_e2, budget, &iterations, &e2);
    result = Py_BuildValue("ildd", status, iterations, e2, best_e2);
out:
    PyBuffer_Release(&mb);
    PyBuffer_Release(&ib);
    PyBuffer_Release(&tb);
    PyBuffer_Release(&xb);
    PyBuffer_Release(&bb);
    return result;
}

static PyMethodDef methods[] = {
    {"start", py_start, METH_VARARGS,
     "start(model, ints, target, x, best, budget, best_e2) -> (status, iterations, e2, best_e2)"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_lm",
                                    "One start of robosim's IK search, compiled.", -1, methods};

PyMODINIT_FUNC PyInit__lm(void) { return PyModule_Create(&module); }
