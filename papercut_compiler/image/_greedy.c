/* The default connectivity strategy's kernel (connect_fast.py explains the method).
 *
 * greedy_connect(lab, cost, free, h, w, n) -> (darkness, merges, stuck)
 *
 *   lab   writable buffer of h*w int32: component labels 1..n, 0 where not paper (updated)
 *   cost  buffer of h*w int32: what adding a pixel costs, 0..255
 *   free  writable buffer of h*w bytes: 1 where a pixel may be added (updated)
 *
 * The paper's greedy loop (Section 3.2): the smallest component is joined to another by the
 * cheapest path of pixels, thickened in its oriented box (Figure 5), until one piece is left.
 * One multi-source Dijkstra from all paper gives every pixel its distance to the nearest paper
 * and the component that is (its cell); the cheapest path out of component A is the cheapest
 * crossing from A's cell into another. Added pixels become sources of a decrease-only Dijkstra
 * that keeps the distances exact. Every queue is Dial's: 256 LIFO stacks in a ring.
 *
 * Plain C and the CPython buffer protocol, no NumPy headers: it builds wherever Python
 * extensions build, and in a second. Floating point is IEEE double without contraction
 * (setup.py passes -ffp-contract=off), so results are the same bytes on every machine.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define BUCKETS 256
#define FAR INT32_MAX
#define EPS 1e-9

typedef struct {
    int64_t *v;
    Py_ssize_t n, cap;
} vec;

static int vec_reserve(vec *a, Py_ssize_t cap) {
    if (cap <= a->cap) return 0;
    Py_ssize_t want = a->cap ? a->cap : 16;
    while (want < cap) want *= 2;
    int64_t *v = realloc(a->v, (size_t)want * sizeof(int64_t));
    if (!v) return -1;
    a->v = v;
    a->cap = want;
    return 0;
}

static int vec_push(vec *a, int64_t x) {
    if (a->n == a->cap && vec_reserve(a, a->n + 1)) return -1;
    a->v[a->n++] = x;
    return 0;
}

typedef struct {
    Py_ssize_t h, w, npx, n;
    int32_t *lab;
    const int32_t *cost;
    uint8_t *free;
    int64_t *parent, *size, *first, *last;
    int32_t *dist, *cell, *pred, *mark;
    int16_t *step;
    int64_t *sources;
    vec changed, members, comps, path, added;
    vec stacks[BUCKETS];
} state;

static inline Py_ssize_t neighbour(const state *s, Py_ssize_t p, int k) {
    Py_ssize_t r = p / s->w, c = p - r * s->w;
    switch (k) {
    case 0: return r > 0 ? p - s->w : -1;
    case 1: return r < s->h - 1 ? p + s->w : -1;
    case 2: return c > 0 ? p - 1 : -1;
    default: return c < s->w - 1 ? p + 1 : -1;
    }
}

static int64_t find(int64_t *parent, int64_t x) {
    int64_t root = x;
    while (parent[root] != root) root = parent[root];
    while (parent[x] != root) {
        int64_t nxt = parent[x];
        parent[x] = root;
        x = nxt;
    }
    return root;
}

/* Decrease-only Dijkstra from src[:nsrc] (at distance 0 in their cells). With `track`, the
 * pixels that move into another cell are listed in s->changed. */
static int sweep(state *s, const int64_t *src, Py_ssize_t nsrc, int track) {
    int64_t current = 0, live = 0;
    Py_ssize_t i = 0;
    s->changed.n = 0;
    for (int b = 0; b < BUCKETS; b++) s->stacks[b].n = 0;
    for (;;) {
        Py_ssize_t p;
        if (i < nsrc) {
            p = (Py_ssize_t)src[i++];
        } else {
            if (live == 0) break;
            vec *stack = &s->stacks[current & (BUCKETS - 1)];
            if (stack->n == 0) {
                current++;
                continue;
            }
            p = (Py_ssize_t)stack->v[--stack->n];
            live--;
            if (s->dist[p] != current) continue;
        }
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, p, k);
            if (q < 0 || s->step[q] < 0) continue;
            int64_t nd = (int64_t)s->dist[p] + s->step[q];
            if (nd < s->dist[q] && nd < FAR) {
                if (track && (s->dist[q] >= FAR || find(s->parent, s->cell[q]) !=
                                                       find(s->parent, s->cell[p]))) {
                    if (vec_push(&s->changed, q)) return -1;
                }
                s->dist[q] = (int32_t)nd;
                s->cell[q] = s->cell[p];
                s->pred[q] = (int32_t)p;
                if (vec_push(&s->stacks[nd & (BUCKETS - 1)], q)) return -1;
                live++;
            }
        }
    }
    return 0;
}

static int member(state *s, int64_t label, int64_t q) {
    if (vec_reserve(&s->members, s->members.n + 2)) return -1;
    int64_t e = s->members.n / 2;
    s->members.v[s->members.n++] = q;
    s->members.v[s->members.n++] = -1;
    if (s->first[label] < 0)
        s->first[label] = e;
    else
        s->members.v[2 * s->last[label] + 1] = e;
    s->last[label] = e;
    return 0;
}

/* List items as frontier members of cell `root` (or, with root < 0, of their own cells); with
 * root >= 0 the items have just joined it, so their neighbours in other cells now border it and
 * are listed in theirs. A list is a chain of (pixel, next) pairs in s->members. */
static int enlist(state *s, const int64_t *items, Py_ssize_t nitems, int64_t root) {
    for (Py_ssize_t i = 0; i < nitems; i++) {
        Py_ssize_t p = (Py_ssize_t)items[i];
        if (member(s, root >= 0 ? root : s->cell[p], p)) return -1;
        if (root < 0) continue;
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, p, k);
            if (q < 0 || s->dist[q] >= FAR) continue;
            int64_t label = find(s->parent, s->cell[q]);
            if (label != root && member(s, label, q)) return -1;
        }
    }
    return 0;
}

/* The cheapest (u, v): u in a's cell, v a neighbour in another. Members that have left the
 * cell or no longer border another are dropped from its list. */
static void cheapest_crossing(state *s, int64_t a, Py_ssize_t *bu, Py_ssize_t *bv) {
    int64_t best = FAR, prev = -1, e = s->first[a];
    int64_t *m = s->members.v;
    *bu = *bv = -1;
    while (e >= 0) {
        Py_ssize_t u = (Py_ssize_t)m[2 * e];
        int64_t nxt = m[2 * e + 1];
        int border = 0;
        if (find(s->parent, s->cell[u]) == a) {
            for (int k = 0; k < 4; k++) {
                Py_ssize_t v = neighbour(s, u, k);
                if (v < 0 || s->dist[v] >= FAR || find(s->parent, s->cell[v]) == a) continue;
                border = 1;
                int64_t c = (int64_t)s->dist[u] + s->dist[v];
                if (c < best) {
                    best = c;
                    *bu = u;
                    *bv = v;
                }
            }
        }
        if (border)
            prev = e;
        else if (prev < 0)
            s->first[a] = nxt;
        else
            m[2 * prev + 1] = nxt;
        if (nxt < 0) s->last[a] = prev;
        e = nxt;
    }
}

/* Figure 5: add the path and the pixels of its oriented box that are no lighter than its
 * lightest pixel and 4-connected to it, to component a. Added pixels go to s->added. */
static int thicken(state *s, int64_t a, int32_t stamp, int64_t *darkness) {
    const int64_t *path = s->path.v;
    Py_ssize_t npath = s->path.n, w = s->w, h = s->h;
    double mr = 0.0, mc = 0.0, srr = 0.0, src = 0.0, scc = 0.0;
    int32_t lightest = 0;
    for (Py_ssize_t i = 0; i < npath; i++) {
        mr += (double)(path[i] / w);
        mc += (double)(path[i] % w);
    }
    mr /= (double)npath;
    mc /= (double)npath;
    for (Py_ssize_t i = 0; i < npath; i++) {
        double dr = (double)(path[i] / w) - mr, dc = (double)(path[i] % w) - mc;
        srr += dr * dr;
        src += dr * dc;
        scc += dc * dc;
        if (s->cost[path[i]] > lightest) lightest = s->cost[path[i]];
    }
    srr /= (double)npath;
    src /= (double)npath;
    scc /= (double)npath;
    double u0 = 1.0, u1 = 0.0;
    if (fabs(src) >= 1e-12) {
        double d = srr - scc;
        double lam = 0.5 * (srr + scc) + sqrt(0.25 * (d * d) + src * src);
        u0 = src;
        u1 = lam - srr;
        double norm = sqrt(u0 * u0 + u1 * u1);
        u0 /= norm;
        u1 /= norm;
    }
    double v0 = -u1, v1 = u0;
    double lo_u = 1e300, hi_u = -1e300, lo_v = 1e300, hi_v = -1e300;
    for (Py_ssize_t i = 0; i < npath; i++) {
        double dr = (double)(path[i] / w) - mr, dc = (double)(path[i] % w) - mc;
        double tu = dr * u0 + dc * u1, tv = dr * v0 + dc * v1;
        if (tu < lo_u) lo_u = tu;
        if (tu > hi_u) hi_u = tu;
        if (tv < lo_v) lo_v = tv;
        if (tv > hi_v) hi_v = tv;
    }
    lo_u -= 0.5 + EPS;
    hi_u += 0.5 + EPS;
    lo_v -= 0.5 + EPS;
    hi_v += 0.5 + EPS;
    Py_ssize_t r0 = h, r1 = -1, c0 = w, c1 = -1;
    const double us[2] = {lo_u, hi_u}, vs[2] = {lo_v, hi_v};
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 2; j++) {
            double rr = mr + us[i] * u0 + vs[j] * v0;
            double cc = mc + us[i] * u1 + vs[j] * v1;
            Py_ssize_t fr = (Py_ssize_t)floor(rr), cr = (Py_ssize_t)ceil(rr);
            Py_ssize_t fc = (Py_ssize_t)floor(cc), cf = (Py_ssize_t)ceil(cc);
            if (fr < r0) r0 = fr;
            if (cr > r1) r1 = cr;
            if (fc < c0) c0 = fc;
            if (cf > c1) c1 = cf;
        }
    }
    if (r0 < 0) r0 = 0;
    if (c0 < 0) c0 = 0;
    if (r1 > h - 1) r1 = h - 1;
    if (c1 > w - 1) c1 = w - 1;
    for (Py_ssize_t r = r0; r <= r1; r++) {
        for (Py_ssize_t c = c0; c <= c1; c++) {
            Py_ssize_t q = r * w + c;
            if (s->lab[q] != 0 || !s->free[q] || s->cost[q] > lightest) continue;
            double tu = ((double)r - mr) * u0 + ((double)c - mc) * u1;
            double tv = ((double)r - mr) * v0 + ((double)c - mc) * v1;
            if (lo_u <= tu && tu <= hi_u && lo_v <= tv && tv <= hi_v) s->mark[q] = stamp;
        }
    }
    vec *out = &s->added;
    out->n = 0;
    *darkness = 0;
    for (Py_ssize_t i = 0; i < npath; i++) {
        Py_ssize_t q = (Py_ssize_t)path[i];
        if (s->lab[q] == 0) {
            s->lab[q] = (int32_t)a;
            s->free[q] = 0;
            if (vec_push(out, q)) return -1;
            *darkness += s->cost[q];
        }
    }
    for (Py_ssize_t head = 0; head < out->n; head++) {
        Py_ssize_t p = (Py_ssize_t)out->v[head];
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, p, k);
            if (q >= 0 && s->mark[q] == stamp && s->lab[q] == 0) {
                s->lab[q] = (int32_t)a;
                s->free[q] = 0;
                if (vec_push(out, q)) return -1;
                *darkness += s->cost[q];
            }
        }
    }
    return 0;
}

static void heap_up(int64_t *heap, Py_ssize_t i, int64_t key) {
    while (i > 0) {
        Py_ssize_t up = (i - 1) >> 1;
        if (heap[up] <= key) break;
        heap[i] = heap[up];
        i = up;
    }
    heap[i] = key;
}

static int heap_push(vec *heap, int64_t key) {
    if (vec_push(heap, key)) return -1;
    heap_up(heap->v, heap->n - 1, key);
    return 0;
}

static int64_t heap_pop(vec *heap) {
    int64_t *v = heap->v, top = v[0], last = v[--heap->n];
    Py_ssize_t n = heap->n, i = 0;
    for (;;) {
        Py_ssize_t child = 2 * i + 1;
        if (child >= n) break;
        if (child + 1 < n && v[child + 1] < v[child]) child++;
        if (v[child] >= last) break;
        v[i] = v[child];
        i = child;
    }
    if (n > 0) v[i] = last;
    return top;
}

/* Join a's root with rb's, the bigger keeping its name; the member lists are spliced. */
static void join(state *s, int64_t a, int64_t rb, Py_ssize_t *alive) {
    int64_t ra = find(s->parent, a);
    if (ra == rb) return;
    if (s->size[ra] < s->size[rb]) {
        int64_t t = ra;
        ra = rb;
        rb = t;
    }
    s->parent[rb] = ra;
    s->size[ra] += s->size[rb];
    (*alive)--;
    if (s->first[rb] >= 0) {
        if (s->first[ra] < 0)
            s->first[ra] = s->first[rb];
        else
            s->members.v[2 * s->last[ra] + 1] = s->first[rb];
        s->last[ra] = s->last[rb];
        s->first[rb] = s->last[rb] = -1;
    }
}

/* One merge: the smallest live component a, joined along its cheapest crossing (u, v). */
static int merge(state *s, int64_t a, Py_ssize_t u, Py_ssize_t v, int32_t stamp,
                 int64_t *darkness, Py_ssize_t *alive) {
    s->path.n = 0;
    Py_ssize_t ends[2] = {u, v};
    for (int i = 0; i < 2; i++) {
        for (Py_ssize_t p = ends[i]; s->lab[p] == 0; p = s->pred[p])
            if (vec_push(&s->path, p)) return -1;
    }
    int64_t other = find(s->parent, s->cell[v]), dark;
    if (thicken(s, a, stamp, &dark)) return -1;
    *darkness += dark;
    const int64_t *added = s->added.v;
    Py_ssize_t nadded = s->added.n;
    s->size[a] += nadded;
    join(s, a, other, alive);
    for (Py_ssize_t i = 0; i < nadded; i++) {
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, (Py_ssize_t)added[i], k);
            if (q >= 0 && s->lab[q] != 0) join(s, a, find(s->parent, s->lab[q]), alive);
        }
    }
    int64_t root = find(s->parent, a);
    Py_ssize_t nmoved = 0;
    for (Py_ssize_t i = 0; i < nadded; i++) {
        Py_ssize_t p = (Py_ssize_t)added[i];
        if (s->dist[p] >= FAR || find(s->parent, s->cell[p]) != root) s->sources[nmoved++] = p;
        s->dist[p] = 0;
        s->cell[p] = (int32_t)root;
        s->pred[p] = -1;
    }
    if (enlist(s, s->sources, nmoved, root)) return -1;
    for (Py_ssize_t i = 0; i < nadded; i++) s->step[added[i]] = -1;
    if (sweep(s, added, nadded, 1)) return -1;
    if (enlist(s, s->changed.v, s->changed.n, root)) return -1;
    return heap_push(&s->comps, (s->size[root] << 32) | root);
}

/* Returns 0, or -1 when memory ran out. */
static int run(state *s, int64_t *darkness, int64_t *merges, int64_t *stuck) {
    Py_ssize_t npx = s->npx, n = s->n;
    for (Py_ssize_t i = 0; i <= n; i++) {
        s->parent[i] = i;
        s->first[i] = s->last[i] = -1;
    }
    for (Py_ssize_t i = 0; i < npx; i++) {
        int32_t label = s->lab[i];
        s->dist[i] = FAR;
        s->pred[i] = -1;
        s->step[i] = -1;
        if (label > 0) {
            s->size[label]++;
            s->dist[i] = 0;
            s->cell[i] = label;
        } else if (s->free[i]) {
            s->step[i] = (int16_t)s->cost[i];
        }
    }
    Py_ssize_t nsources = 0;
    for (Py_ssize_t i = 0; i < npx; i++) {
        if (s->lab[i] <= 0) continue;
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, i, k);
            if (q >= 0 && s->step[q] >= 0) {
                s->sources[nsources++] = i;
                break;
            }
        }
    }
    if (sweep(s, s->sources, nsources, 0)) return -1;
    Py_ssize_t nfront = 0;
    for (Py_ssize_t i = 0; i < npx; i++) {
        if (s->dist[i] >= FAR) continue;
        for (int k = 0; k < 4; k++) {
            Py_ssize_t q = neighbour(s, i, k);
            if (q >= 0 && s->dist[q] < FAR && s->cell[q] != s->cell[i]) {
                s->sources[nfront++] = i;
                break;
            }
        }
    }
    if (enlist(s, s->sources, nfront, -1)) return -1;
    Py_ssize_t alive = 0;
    for (Py_ssize_t label = 1; label <= n; label++) {
        if (s->size[label] > 0) {
            if (heap_push(&s->comps, (s->size[label] << 32) | label)) return -1;
            alive++;
        }
    }
    int32_t it = 0;
    *darkness = *merges = *stuck = 0;
    while (alive > 1 && s->comps.n > 0) {
        int64_t key = heap_pop(&s->comps), a = key & 0xFFFFFFFF;
        if (s->parent[a] != a || s->size[a] != key >> 32) continue;
        it++;
        Py_ssize_t u, v;
        cheapest_crossing(s, a, &u, &v);
        if (u < 0) {
            *stuck = a;
            return 0;
        }
        if (merge(s, a, u, v, it, darkness, &alive)) return -1;
        (*merges)++;
    }
    return 0;
}

static void release(state *s) {
    free(s->parent);
    free(s->size);
    free(s->first);
    free(s->last);
    free(s->dist);
    free(s->cell);
    free(s->pred);
    free(s->mark);
    free(s->step);
    free(s->sources);
    free(s->changed.v);
    free(s->members.v);
    free(s->comps.v);
    free(s->path.v);
    free(s->added.v);
    for (int b = 0; b < BUCKETS; b++) free(s->stacks[b].v);
}

static PyObject *greedy_connect(PyObject *self, PyObject *args) {
    Py_buffer lab, cost, fr;
    Py_ssize_t h, w, n;
    if (!PyArg_ParseTuple(args, "w*y*w*nnn", &lab, &cost, &fr, &h, &w, &n)) return NULL;
    PyObject *result = NULL;
    state s;
    memset(&s, 0, sizeof s);
    Py_ssize_t npx = h * w;
    if (h <= 0 || w <= 0 || n < 0 || n >= ((Py_ssize_t)1 << 31) || npx >= ((Py_ssize_t)1 << 31) ||
        lab.len != npx * 4 || cost.len != npx * 4 || fr.len != npx) {
        PyErr_SetString(PyExc_ValueError,
                        "greedy_connect: lab and cost need h*w int32, free h*w bytes");
        goto done;
    }
    s.h = h, s.w = w, s.npx = npx, s.n = n;
    s.lab = lab.buf;
    s.cost = cost.buf;
    s.free = fr.buf;
    s.parent = malloc((size_t)(n + 1) * sizeof(int64_t));
    s.size = calloc((size_t)(n + 1), sizeof(int64_t));
    s.first = malloc((size_t)(n + 1) * sizeof(int64_t));
    s.last = malloc((size_t)(n + 1) * sizeof(int64_t));
    s.dist = malloc((size_t)npx * sizeof(int32_t));
    s.cell = calloc((size_t)npx, sizeof(int32_t));
    s.pred = malloc((size_t)npx * sizeof(int32_t));
    s.mark = calloc((size_t)npx, sizeof(int32_t));
    s.step = malloc((size_t)npx * sizeof(int16_t));
    s.sources = malloc((size_t)npx * sizeof(int64_t));
    int64_t darkness = 0, merges = 0, stuck = 0;
    int failed = !s.parent || !s.size || !s.first || !s.last || !s.dist || !s.cell || !s.pred ||
                 !s.mark || !s.step || !s.sources || vec_reserve(&s.members, npx / 2 + 2048);
    if (!failed) {
        Py_BEGIN_ALLOW_THREADS failed = run(&s, &darkness, &merges, &stuck);
        Py_END_ALLOW_THREADS
    }
    if (failed)
        PyErr_NoMemory();
    else
        result = Py_BuildValue("LLL", (long long)darkness, (long long)merges, (long long)stuck);
done:
    release(&s);
    PyBuffer_Release(&lab);
    PyBuffer_Release(&cost);
    PyBuffer_Release(&fr);
    return result;
}

static PyMethodDef methods[] = {
    {"greedy_connect", greedy_connect, METH_VARARGS,
     "greedy_connect(lab, cost, free, h, w, n) -> (darkness, merges, stuck label or 0)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_greedy", "The compiled kernel of connect_fast.py.", -1, methods,
};

/* ABI: the version of this module's arguments and results; the Python side uses the module only
   when it matches its own (a module built from an older source is treated as not built). */
PyMODINIT_FUNC PyInit__greedy(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "ABI", 1) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
