/* The curve fit's kernel (curves.py explains the method): every run split until it fits.
 *
 * fit_runs(zx, zy, ux, uy, length, s, nm, tcx, tcy, a, b, straight, tax, tay, tbx, tby, tol,
 *          rounds, k_small, k_large, margin)
 *     -> (a, b, cubic, c1x, c1y, c2x, c2y) as bytes (int64, int64, uint8, then doubles)
 *
 *   per vertex of the batch (m of each): position, unit direction and length of the edge it
 *   begins, arc length from its sequence's start (double) and from the batch's (int64 nm),
 *   central tangent; per run (r of each): first and last vertex (int64), straight (uint8),
 *   end tangents; the tolerance; curves.NEWTON_ROUNDS, the two SAMPLE_CLASSES (a run of at
 *   most k_small edges is sampled k_small times, a longer one k_large: powers of two) and
 *   SPLIT_MARGIN.
 *
 * The numpy rounds of curves.py (`_fit_runs_np`) do the same arithmetic on every run at once,
 * one level of splitting per round; this does it run by run, depth first. Each run's segments
 * depend on that run alone, so the two give the same segments, and the same bits: the same
 * IEEE double operations in the same order (sums of the samples as the same tree), no
 * contraction into fused multiply-adds (setup.py passes -ffp-contract=off), sqrt for every
 * length. tests/test_curves_kernel.py compares them.
 *
 * Plain C and the CPython buffer protocol, no NumPy headers, as _greedy.c.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define KMAX 64
#define MAX_EDGE_SAMPLES 64

typedef struct {
    const double *zx, *zy, *ux, *uy, *len, *s, *tcx, *tcy;
    const int64_t *nm;
    double tol;
    int rounds, k_small, k_large, margin; /* curves.NEWTON_ROUNDS, SAMPLE_CLASSES, SPLIT_MARGIN */
    double *uv, *errv, *erre; /* scratch, one per vertex of the longest run */
} data;

typedef struct {
    int64_t a, b;
    int straight;
    double tax, tay, tbx, tby;
} item;

typedef struct {
    int64_t *a, *b;
    uint8_t *cubic;
    double *c1x, *c1y, *c2x, *c2y;
    Py_ssize_t n, cap;
} segs;

static double hyp(double x, double y) { return sqrt(x * x + y * y); }

/* numpy's maximum and clip on doubles (NaN propagates) */
static double npmax(double a, double b) { return (a >= b || isnan(a)) ? a : b; }

static double clip01(double v) {
    if (isnan(v)) return v;
    v = v > 0.0 ? v : 0.0;
    return v < 1.0 ? v : 1.0;
}

static double seg_dist(double px, double py, double ax, double ay, double bx, double by,
                       double length) {
    double dx = px - ax, dy = py - ay;
    double t = length > 0 ? (dx * bx + dy * by) / (length * length) : 0.0;
    t = clip01(t);
    return hyp(dx - t * bx, dy - t * by);
}

static int push_seg(segs *o, int64_t a, int64_t b, int cubic, double c1x, double c1y,
                    double c2x, double c2y) {
    if (o->n == o->cap) return -1; /* cannot happen: a segment covers at least one edge */
    Py_ssize_t i = o->n++;
    o->a[i] = a;
    o->b[i] = b;
    o->cubic[i] = (uint8_t)cubic;
    o->c1x[i] = c1x;
    o->c1y[i] = c1y;
    o->c2x[i] = c2x;
    o->c2y[i] = c2y;
    return 0;
}

/* Least-squares handles along the end tangents (curves._handles). The seven sums over the
 * samples are taken together, each as the same tree as curves._tree_sum. */
static void handles(int k, const double *px, const double *py, const double *u, double p0x,
                    double p0y, double p3x, double p3y, double tax, double tay, double tbx,
                    double tby, double arc, double c[4]) {
    double v[KMAX][8];
    for (int j = 0; j < k; j++) {
        double mt = 1.0 - u[j];
        double b1 = 3.0 * mt * mt * u[j];
        double b2 = 3.0 * mt * u[j] * u[j];
        double e0 = mt * mt * mt + b1;
        double e3 = b2 + u[j] * u[j] * u[j];
        double rx = px[j] - p0x * e0 - p3x * e3;
        double ry = py[j] - p0y * e0 - p3y * e3;
        v[j][0] = b1 * b1;
        v[j][1] = b2 * b2;
        v[j][2] = b1 * b2;
        v[j][3] = rx * b1;
        v[j][4] = ry * b1;
        v[j][5] = rx * b2;
        v[j][6] = ry * b2;
        v[j][7] = 0.0;
    }
    for (int len = k; len > 1; len /= 2)
        for (int i = 0; i < len / 2; i++)
            for (int q = 0; q < 8; q++) v[i][q] = v[2 * i][q] + v[2 * i + 1][q];
    double s11 = v[0][0], s22 = v[0][1], s12 = v[0][2];
    double r1x = v[0][3], r1y = v[0][4], r2x = v[0][5], r2y = v[0][6];
    double c12 = -(tax * tbx + tay * tby) * s12;
    double x1 = r1x * tax + r1y * tay;
    double x2 = -(r2x * tbx + r2y * tby);
    double det = s11 * s22 - c12 * c12;
    int good = fabs(det) > 1e-12 * s11 * s22;
    double safe = good ? det : 1.0;
    double al1 = (x1 * s22 - x2 * c12) / safe;
    double al2 = (s11 * x2 - c12 * x1) / safe;
    double span = hyp(p3x - p0x, p3y - p0y);
    int bad = !good || (al1 < 1e-6 * span) || (al2 < 1e-6 * span) || (al1 > arc) || (al2 > arc);
    if (bad) {
        al1 = span / 3.0;
        al2 = span / 3.0;
    }
    c[0] = p0x + al1 * tax;
    c[1] = p0y + al1 * tay;
    c[2] = p3x - al2 * tbx;
    c[3] = p3y - al2 * tby;
}

/* power-basis coefficients of one coordinate (curves._power) */
static void power(double p0, double c1, double c2, double p3, double k[4]) {
    k[0] = p0;
    k[1] = 3.0 * (c1 - p0);
    k[2] = 3.0 * (c2 - 2.0 * c1 + p0);
    k[3] = p3 - p0 + 3.0 * (c1 - c2);
}

static double at_u(const double k[4], double u) {
    return ((k[3] * u + k[2]) * u + k[1]) * u + k[0];
}

/* One run fitted with a cubic and checked both ways (curves._fit_cubics); returns whether it
 * was accepted, the handles in c, and otherwise the vertex to split at in *split. */
static int fit_cubic(const data *d, const item *it, double c[4], int64_t *split) {
    const int64_t a = it->a, b = it->b, n = b - a;
    const int64_t *nm = d->nm;
    const int k = n <= d->k_small ? d->k_small : d->k_large;
    double px[KMAX], py[KMAX], u[KMAX], un[KMAX];
    double p0x = d->zx[a], p0y = d->zy[a], p3x = d->zx[b], p3y = d->zy[b];
    double arc = d->s[b] - d->s[a];
    int64_t span = nm[b] - nm[a];
    for (int j = 0; j < k; j++) {
        int64_t target = nm[a] + ((int64_t)j * span) / (k - 1);
        /* the last vertex e in [a, b] with nm[e] <= target, then at most b - 1 */
        int64_t lo = a, hi = b;
        while (lo < hi) {
            int64_t mid = lo + (hi - lo + 1) / 2;
            if (nm[mid] <= target)
                lo = mid;
            else
                hi = mid - 1;
        }
        int64_t e = lo < b - 1 ? lo : b - 1;
        double dd = (double)(target - nm[e]) * 1e-9;
        px[j] = d->zx[e] + dd * d->ux[e];
        py[j] = d->zy[e] + dd * d->uy[e];
        u[j] = (double)j / (double)(k - 1);
    }
    px[0] = p0x;
    py[0] = p0y;
    px[k - 1] = p3x;
    py[k - 1] = p3y;
    handles(k, px, py, u, p0x, p0y, p3x, p3y, it->tax, it->tay, it->tbx, it->tby, arc, c);
    for (int round = 0; round < d->rounds; round++) {
        double kx[4], ky[4];
        power(p0x, c[0], c[2], p3x, kx);
        power(p0y, c[1], c[3], p3y, ky);
        /* the arithmetic first, in a loop without branches (the compiler vectorises it) */
        double num[KMAX], den[KMAX];
        for (int j = 0; j < k; j++) {
            double uj = u[j];
            double qx = ((kx[3] * uj + kx[2]) * uj + kx[1]) * uj + kx[0] - px[j];
            double q1x = (3.0 * kx[3] * uj + 2.0 * kx[2]) * uj + kx[1];
            double q2x = 6.0 * kx[3] * uj + 2.0 * kx[2];
            double qy = ((ky[3] * uj + ky[2]) * uj + ky[1]) * uj + ky[0] - py[j];
            double q1y = (3.0 * ky[3] * uj + 2.0 * ky[2]) * uj + ky[1];
            double q2y = 6.0 * ky[3] * uj + 2.0 * ky[2];
            num[j] = qx * q1x + qy * q1y;
            den[j] = (q1x * q1x + qx * q2x) + (q1y * q1y + qy * q2y);
        }
        for (int j = 0; j < k; j++) {
            double step = den[j] > 0 ? num[j] / den[j] : 0.0;
            un[j] = clip01(u[j] - step);
        }
        un[0] = 0.0;
        un[k - 1] = 1.0;
        int back = 0;
        for (int j = 0; j + 1 < k; j++)
            if (un[j + 1] - un[j] < 0) back = 1;
        /* parameters kept or unchanged: c stays as it is, and so would every later round */
        if (back || !memcmp(u, un, sizeof(double) * (size_t)k)) break;
        memcpy(u, un, sizeof(double) * (size_t)k);
        handles(k, px, py, u, p0x, p0y, p3x, p3y, it->tax, it->tay, it->tbx, it->tby, arc, c);
    }
    /* every vertex's parameter, interpolated between the samples' */
    double *uv = d->uv, *errv = d->errv, *erre = d->erre;
    double scale = (double)(k - 1) / (double)span;
    for (int64_t i = 0; i <= n; i++) {
        double x = (double)(nm[a + i] - nm[a]) * scale;
        int64_t j = (int64_t)floor(x);
        if (j < 0) j = 0;
        if (j > k - 2) j = k - 2;
        double lo = u[j];
        uv[i] = lo + (x - (double)j) * (u[j + 1] - lo);
    }
    uv[0] = 0.0;
    uv[n] = 1.0;
    double kx[4], ky[4];
    power(p0x, c[0], c[2], p3x, kx);
    power(p0y, c[1], c[3], p3y, ky);
    const double tol = d->tol;
    /* (a) every vertex near the curve, at its parameter */
    int ok = 1;
    for (int64_t i = 0; i <= n; i++) {
        errv[i] = hyp(at_u(kx, uv[i]) - d->zx[a + i], at_u(ky, uv[i]) - d->zy[a + i]);
        if (!(errv[i] <= tol)) ok = 0;
    }
    /* (b) the curve near the polyline, edge by edge */
    for (int64_t i = 0; i < n; i++) erre[i] = 0.0;
    if (ok) {
        double acc = npmax(hyp(2.0 * kx[2], 2.0 * ky[2]),
                           hyp(6.0 * kx[3] + 2.0 * kx[2], 6.0 * ky[3] + 2.0 * ky[2]));
        double h = sqrt(0.8 * tol / npmax(acc, 1e-300));
        for (int64_t i = 0; i < n; i++) {
            double u0 = uv[i], u1 = uv[i + 1];
            double cnt = ceil(fabs(u1 - u0) / h);
            cnt = cnt < 1 ? 1 : (cnt > MAX_EDGE_SAMPLES ? MAX_EDGE_SAMPLES : cnt);
            int64_t m = (int64_t)cnt;
            double gap = (u1 - u0) / (double)m;
            double slack = acc * gap * gap / 8.0;
            double bound = npmax(errv[i], errv[i + 1]) + slack;
            if (m > 1) {
                int64_t g = a + i;
                double length = d->len[g];
                double bx = length * d->ux[g], by = length * d->uy[g];
                double worst = 0.0;
                for (int64_t st = 1; st < m; st++) {
                    double us = u0 + (double)st * gap;
                    double ds = seg_dist(at_u(kx, us), at_u(ky, us), d->zx[g], d->zy[g], bx, by,
                                         length);
                    worst = st == 1 ? ds : npmax(worst, ds);
                }
                bound = npmax(bound, worst + slack);
            }
            erre[i] = bound;
            if (!(bound <= tol)) ok = 0;
        }
    }
    if (ok) return 1;
    /* the interior vertex of largest error, not within n / margin edges of either end */
    int64_t keep = n / d->margin;
    int64_t lo = keep > 1 ? keep : 1;
    int64_t hi = n - keep < n - 1 ? n - keep : n - 1;
    double best = 0.0;
    int64_t at = lo;
    for (int64_t i = lo; i <= hi; i++) {
        double sc = errv[i];
        if (i < n) sc = npmax(sc, erre[i]);
        if (i > 0) sc = npmax(sc, erre[i - 1]);
        if (i == lo || sc > best) {
            best = sc;
            at = i;
        }
    }
    *split = a + at;
    return 0;
}

typedef struct {
    item *v;
    Py_ssize_t n, cap;
} stack;

static int stack_push(stack *s, item it) {
    if (s->n == s->cap) {
        Py_ssize_t want = s->cap ? 2 * s->cap : 64;
        item *v = realloc(s->v, (size_t)want * sizeof(item));
        if (!v) return -1;
        s->v = v;
        s->cap = want;
    }
    s->v[s->n++] = it;
    return 0;
}

/* One run from the stack: a line, or a cubic, or split in two pushed back. */
static int process(const data *d, item it, stack *st, segs *out) {
    const int64_t a = it.a, b = it.b;
    double ax = d->zx[a], ay = d->zy[a];
    double abx = d->zx[b] - ax, aby = d->zy[b] - ay;
    double l = hyp(abx, aby);
    double mx = 0.0;
    int64_t arg = a;
    for (int64_t g = a; g <= b; g++) {
        double dv = seg_dist(d->zx[g], d->zy[g], ax, ay, abx, aby, l);
        if (g == a || dv > mx || (isnan(dv) && !isnan(mx))) {
            mx = dv;
            arg = g;
        }
    }
    if (mx <= d->tol) return push_seg(out, a, b, 0, 0.0, 0.0, 0.0, 0.0);
    int64_t k;
    if (it.straight) {
        k = arg;
        /* not reached with finite coordinates (curves._sequences refuses others) */
        if (k <= a || k >= b) return push_seg(out, a, b, 0, 0.0, 0.0, 0.0, 0.0);
    } else {
        double c[4];
        if (fit_cubic(d, &it, c, &k)) return push_seg(out, a, b, 1, c[0], c[1], c[2], c[3]);
    }
    item left = {a, k, it.straight, it.tax, it.tay, d->tcx[k], d->tcy[k]};
    item right = {k, b, it.straight, d->tcx[k], d->tcy[k], it.tbx, it.tby};
    if (stack_push(st, right) || stack_push(st, left)) return -1;
    return 0;
}

#define NBUF 16

static PyObject *fit_runs(PyObject *self, PyObject *args) {
    Py_buffer buf[NBUF];
    double tol;
    int rounds, k_small, k_large, margin;
    memset(buf, 0, sizeof buf);
    if (!PyArg_ParseTuple(args, "y*y*y*y*y*y*y*y*y*y*y*y*y*y*y*y*diiii", &buf[0], &buf[1],
                          &buf[2], &buf[3], &buf[4], &buf[5], &buf[6], &buf[7], &buf[8], &buf[9],
                          &buf[10], &buf[11], &buf[12], &buf[13], &buf[14], &buf[15], &tol,
                          &rounds, &k_small, &k_large, &margin))
        return NULL;
    PyObject *result = NULL;
    stack st = {NULL, 0, 0};
    segs out;
    memset(&out, 0, sizeof out);
    data d;
    memset(&d, 0, sizeof d);
    /* per vertex: 0-5 and 7-8 doubles, 6 int64; per run: 9-10 int64, 11 bytes, 12-15 doubles */
    Py_ssize_t m = buf[0].len / 8, r = buf[9].len / 8;
    int sizes_ok = buf[9].len == r * 8 && buf[10].len == r * 8 && buf[11].len == r && tol > 0 &&
                   rounds >= 0 && margin >= 2 && k_small >= 2 && k_small <= k_large &&
                   k_large <= KMAX && (k_small & (k_small - 1)) == 0 &&
                   (k_large & (k_large - 1)) == 0;
    for (int i = 0; i < 9; i++) sizes_ok = sizes_ok && buf[i].len == m * 8;
    for (int i = 12; i < 16; i++) sizes_ok = sizes_ok && buf[i].len == r * 8;
    if (!sizes_ok) {
        PyErr_SetString(PyExc_ValueError, "fit_runs: arrays of inconsistent sizes, or bad settings");
        goto done;
    }
    const int64_t *ra = buf[9].buf, *rb = buf[10].buf;
    const uint8_t *rs = buf[11].buf;
    const double *tax = buf[12].buf, *tay = buf[13].buf, *tbx = buf[14].buf, *tby = buf[15].buf;
    Py_ssize_t edges = 0, longest = 0;
    for (Py_ssize_t i = 0; i < r; i++) {
        if (!(0 <= ra[i] && ra[i] < rb[i] && rb[i] < m)) {
            PyErr_SetString(PyExc_ValueError, "fit_runs: a run outside the vertices");
            goto done;
        }
        edges += rb[i] - ra[i];
        if (rb[i] - ra[i] > longest) longest = rb[i] - ra[i];
    }
    d.zx = buf[0].buf;
    d.zy = buf[1].buf;
    d.ux = buf[2].buf;
    d.uy = buf[3].buf;
    d.len = buf[4].buf;
    d.s = buf[5].buf;
    d.nm = buf[6].buf;
    d.tcx = buf[7].buf;
    d.tcy = buf[8].buf;
    d.tol = tol;
    d.rounds = rounds;
    d.k_small = k_small;
    d.k_large = k_large;
    d.margin = margin;
    size_t nd = (size_t)longest + 1;
    d.uv = malloc(3 * nd * sizeof(double));
    size_t cap = (size_t)edges + 1;
    out.cap = (Py_ssize_t)edges;
    out.a = malloc(cap * sizeof(int64_t));
    out.b = malloc(cap * sizeof(int64_t));
    out.cubic = malloc(cap);
    double *cs = malloc(4 * cap * sizeof(double));
    if (!d.uv || !out.a || !out.b || !out.cubic || !cs) {
        free(cs);
        PyErr_NoMemory();
        goto done;
    }
    d.errv = d.uv + nd;
    d.erre = d.uv + 2 * nd;
    out.c1x = cs;
    out.c1y = cs + cap;
    out.c2x = cs + 2 * cap;
    out.c2y = cs + 3 * cap;
    for (Py_ssize_t i = 0; i < r; i++) {
        item it = {ra[i], rb[i], rs[i] != 0, tax[i], tay[i], tbx[i], tby[i]};
        if (stack_push(&st, it)) {
            PyErr_NoMemory();
            goto done;
        }
        while (st.n) {
            item top = st.v[--st.n];
            if (process(&d, top, &st, &out)) {
                PyErr_SetString(PyExc_MemoryError, "fit_runs: out of memory");
                goto done;
            }
        }
    }
    Py_ssize_t n = out.n;
    result = Py_BuildValue(
        "(y#y#y#y#y#y#y#)", (const char *)out.a, n * 8, (const char *)out.b, n * 8,
        (const char *)out.cubic, n, (const char *)out.c1x, n * 8, (const char *)out.c1y, n * 8,
        (const char *)out.c2x, n * 8, (const char *)out.c2y, n * 8);
done:
    free(st.v);
    free(d.uv);
    free(out.a);
    free(out.b);
    free(out.cubic);
    free(out.c1x);
    for (int i = 0; i < NBUF; i++)
        if (buf[i].obj) PyBuffer_Release(&buf[i]);
    return result;
}

static PyMethodDef methods[] = {
    {"fit_runs", fit_runs, METH_VARARGS,
     "fit_runs(zx, zy, ux, uy, length, s, nm, tcx, tcy, a, b, straight, tax, tay, tbx, tby, "
     "tol, rounds, k_small, k_large, margin) -> (a, b, cubic, c1x, c1y, c2x, c2y) as bytes"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_curvefit", "The compiled kernel of curves.py's fit.", -1, methods,
};

/* ABI: the version of this module's arguments and results; the Python side uses the module only
   when it matches its own (a module built from an older source is treated as not built). */
PyMODINIT_FUNC PyInit__curvefit(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "ABI", 1) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
