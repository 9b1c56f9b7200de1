/*
 * The compiled search kernels of the planners: best-first search (astar, dijkstra, greedy and
 * the lab's A*), Theta* (theta_star) and the recording jump point search (jps when its search
 * is recorded). Each is the plain-Python reference beside this file (best_first.py,
 * theta_star.py, recorded_jps.py, their building blocks in layered.py) written in C, step for
 * step, so that both find the same paths with the same expansions: the tests hold them to it.
 *
 * Search memory lives in a Workspace kept between queries (one per thread): per-state arrays
 * validated by a per-query stamp, so a query never clears or fills memory for states it does
 * not reach, and its cost follows the work done, not the map's size. Untouched memory is never
 * paged in. The search runs without the GIL.
 *
 * Floating point: every length is computed by the same operations in the same order as in the
 * references (built with -ffp-contract=off: no fused multiply-adds), so results are exact
 * across platforms; Euclidean distances are sqrt of exact integer sums, correctly rounded.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FREE 0
#define ZONE 1
#define BLOCKED 2

static const double SQRT2 = 1.4142135623730951; /* np.sqrt(2.0) */

/* The 8 neighbour offsets (di, dj): the 4 straight ones first, then the 4 diagonals. */
static const int64_t OFF_I[8] = {-1, 0, 0, 1, -1, -1, 1, 1};
static const int64_t OFF_J[8] = {0, -1, 1, 0, -1, 1, -1, 1};

/* ------------------------------------------------------------------------ open list */

/* A row of the open list; rows compare lexicographically, the state last. */
typedef struct {
    double zk, key, tie;
    int64_t state;
} Row;

static inline int row_less(const Row *a, const Row *b) {
    if (a->zk != b->zk) return a->zk < b->zk;
    if (a->key != b->key) return a->key < b->key;
    if (a->tie != b->tie) return a->tie < b->tie;
    return a->state < b->state;
}

/* ------------------------------------------------------------------------ workspace */

/* The state of a search node, one cache-line half: length so far (cells), mark (the query's
 * stamp << 2 | unverified << 1 | closed; another stamp means untouched), parent state (-1
 * none), and the straight and diagonal step counts of the length and of the zone cost. */
typedef struct {
    double g;
    uint32_t mark;
    int32_t parent;
    int32_t ga, gb, za, zb;
} Node;

typedef struct {
    PyObject_HEAD
    uint32_t stamp; /* of the current query, 1 .. 2**30 - 2 */
    Node *node;
    int64_t n_node;
    double *gz; /* zone cost, cells (only for queries with an end in the zone) */
    int64_t n_gz;
    Row *heap;
    int64_t n_heap;
    int64_t *order; /* the expansion order, when recorded */
    int64_t n_order;
} Workspace;

#define CLOSED 1u
#define UNVERIFIED 2u
#define STAMP_LIMIT (((uint32_t)1 << 30) - 1)

/* Makes *ptr hold at least need items (contents undefined); 0, or -1 out of memory. */
static int reserve(void **ptr, int64_t *len, int64_t need, size_t item) {
    if (*len >= need) return 0;
    free(*ptr);
    *ptr = malloc((size_t)need * item);
    if (*ptr == NULL) {
        *len = 0;
        return -1;
    }
    *len = need;
    return 0;
}

/* Doubles a buffer, keeping its first `used` items; 0, or -1 out of memory. */
static int regrow(void **ptr, int64_t *len, int64_t used, size_t item) {
    const int64_t more = *len > 0 ? 2 * *len : 1024;
    void *bigger = realloc(*ptr, (size_t)more * item);
    (void)used;
    if (bigger == NULL) return -1;
    *ptr = bigger;
    *len = more;
    return 0;
}

/* Starts a query on n_states states: nodes with room (a fresh array is zero: untouched), the
 * next stamp, and room for the zone costs when the query needs them. 0, or -1 out of memory. */
static int begin_query(Workspace *ws, int64_t n_states, int zone_mode) {
    if (ws->n_node < n_states) {
        free(ws->node);
        /* calloc: fresh zero pages, paged in only where a query touches them */
        ws->node = calloc((size_t)n_states, sizeof(Node));
        if (ws->node == NULL) {
            ws->n_node = 0;
            return -1;
        }
        ws->n_node = n_states;
        ws->stamp = 0;
    }
    ws->stamp++;
    if (ws->stamp >= STAMP_LIMIT) {
        for (int64_t s = 0; s < ws->n_node; s++) ws->node[s].mark = 0;
        ws->stamp = 1;
    }
    if (zone_mode && reserve((void **)&ws->gz, &ws->n_gz, n_states, sizeof(double)) < 0) return -1;
    if (ws->n_heap < 1024 && reserve((void **)&ws->heap, &ws->n_heap, 1024, sizeof(Row)) < 0)
        return -1;
    if (ws->n_order < 1024 && reserve((void **)&ws->order, &ws->n_order, 1024, sizeof(int64_t)) < 0)
        return -1;
    return 0;
}

/* One query's view of the workspace. */
typedef struct {
    Workspace *ws;
    uint32_t cur; /* stamp << 2 */
    int zone_mode;
    int64_t size;  /* rows on the heap */
    int64_t count; /* recorded expansions */
} Query;

/* Gives state s its initial values the first time the query meets it. */
static inline void touch(Query *q, int64_t s) {
    Node *n = &q->ws->node[s];
    if ((n->mark & ~(CLOSED | UNVERIFIED)) == q->cur) return;
    n->mark = q->cur;
    n->g = INFINITY;
    n->parent = -1;
    n->ga = n->gb = n->za = n->zb = 0;
    if (q->zone_mode) q->ws->gz[s] = INFINITY;
}

/* Closed in this query (a mark of another stamp is untouched, whatever its flags). */
static inline int is_closed(const Query *q, int64_t s) {
    return (q->ws->node[s].mark & ~UNVERIFIED) == (q->cur | CLOSED);
}
static inline void set_closed(Query *q, int64_t s) { q->ws->node[s].mark |= CLOSED; }
static inline void set_open(Query *q, int64_t s) { q->ws->node[s].mark &= ~CLOSED; }
static inline int is_unverified(const Query *q, int64_t s) {
    return (q->ws->node[s].mark & UNVERIFIED) != 0;
}
static inline void set_unverified(Query *q, int64_t s, int on) {
    Node *n = &q->ws->node[s];
    n->mark = on ? (n->mark | UNVERIFIED) : (n->mark & ~UNVERIFIED);
}

/* Pushes a row; 0, or -1 out of memory. */
static int push(Query *q, double zk, double key, double tie, int64_t state) {
    Workspace *ws = q->ws;
    if (q->size == ws->n_heap && regrow((void **)&ws->heap, &ws->n_heap, q->size, sizeof(Row)) < 0)
        return -1;
    Row *heap = ws->heap;
    const Row row = {zk, key, tie, state};
    int64_t pos = q->size++;
    /* move parents down into the hole until the new row's place is found */
    while (pos > 0) {
        const int64_t up = (pos - 1) >> 1;
        if (!row_less(&row, &heap[up])) break;
        heap[pos] = heap[up];
        pos = up;
    }
    heap[pos] = row;
    return 0;
}

/* Removes the smallest row; returns its state. */
static int64_t pop(Query *q) {
    Row *heap = q->ws->heap;
    const int64_t top = heap[0].state;
    const int64_t size = --q->size;
    const Row last = heap[size];
    int64_t pos = 0;
    /* move the smaller child up into the hole until the last row fits there */
    for (;;) {
        int64_t child = 2 * pos + 1;
        if (child >= size) break;
        if (child + 1 < size && row_less(&heap[child + 1], &heap[child])) child++;
        if (!row_less(&heap[child], &last)) break;
        heap[pos] = heap[child];
        pos = child;
    }
    if (size > 0) heap[pos] = last;
    return top;
}

static int record(Query *q, int64_t cell) {
    Workspace *ws = q->ws;
    if (q->count == ws->n_order &&
        regrow((void **)&ws->order, &ws->n_order, q->count, sizeof(int64_t)) < 0)
        return -1;
    ws->order[q->count++] = cell;
    return 0;
}

/* ------------------------------------------------------------------------ layered graph */

/* Phase (0, 1, 2) of a state: see layered.py. */
static inline int phase_of(int64_t state, const uint8_t *classes, int64_t n_cells, int start_zone) {
    if (state >= n_cells) return 2;
    if (classes[state] == ZONE) return start_zone ? 0 : 2;
    return 1;
}

/* State reached by stepping into `cell` from a state of `phase`, or -1 if forbidden. */
static inline int64_t step_target(int phase, int64_t cell, int cell_class, int goal_zone,
                                  int64_t layers, int64_t n_cells) {
    if (cell_class == BLOCKED) return -1;
    if (phase == 0) return cell;
    if (phase == 1) {
        if (cell_class == FREE) return cell;
        if (goal_zone) return cell + (layers - 1) * n_cells;
        return -1;
    }
    if (cell_class == ZONE) return cell + (layers - 1) * n_cells;
    return -1;
}

/* Highest class the two orthogonal cells of a diagonal step may have (no corner cutting). */
static inline int corner_class_limit(int phase, int cell_class) {
    return (phase == 1 && cell_class == FREE) ? FREE : ZONE;
}

static inline int64_t iabs(int64_t x) { return x < 0 ? -x : x; }
static inline int64_t imin(int64_t a, int64_t b) { return a < b ? a : b; }
static inline int64_t imax(int64_t a, int64_t b) { return a > b ? a : b; }

static inline double octile_distance(int64_t di, int64_t dj) {
    const int64_t a = iabs(di), b = iabs(dj);
    return (SQRT2 - 1.0) * (double)imin(a, b) + (double)imax(a, b);
}

/* sqrt of an exact integer: correctly rounded everywhere (unlike hypot). */
static inline double euclid(int64_t di, int64_t dj) { return sqrt((double)(di * di + dj * dj)); }

/* Whether the segment between two cell centres touches only cells of class <= limit: the
 * supercover walk of layered.line_clear. */
static int line_clear(const uint8_t *grid, int64_t width, int64_t i0, int64_t j0, int64_t i1,
                      int64_t j1, int limit) {
    const int64_t ni = iabs(i1 - i0), nj = iabs(j1 - j0);
    const int64_t si = i1 > i0 ? 1 : -1, sj = j1 > j0 ? 1 : -1;
    int64_t i = i0, j = j0, ix = 0, jx = 0;
    if (grid[i * width + j] > limit) return 0;
    while (ix < ni || jx < nj) {
        const int64_t ti = (1 + 2 * ix) * nj, tj = (1 + 2 * jx) * ni;
        if (ti == tj) {
            if (grid[(i + si) * width + j] > limit || grid[i * width + j + sj] > limit) return 0;
            i += si;
            j += sj;
            ix++;
            jx++;
        } else if (ti < tj) {
            i += si;
            ix++;
        } else {
            j += sj;
            jx++;
        }
        if (grid[i * width + j] > limit) return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ results */

typedef struct {
    int64_t found; /* goal state reached, -1 none */
    int64_t expanded;
    int failed; /* out of memory */
} Outcome;

/* The cells of the heap rows whose state is not closed, as bytes of int64. */
static PyObject *open_cells(Query *q, int64_t n_cells) {
    PyObject *out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(q->size * 8));
    if (out == NULL) return NULL;
    int64_t *cells = (int64_t *)PyBytes_AS_STRING(out);
    int64_t count = 0;
    for (int64_t k = 0; k < q->size; k++) {
        const int64_t s = q->ws->heap[k].state;
        if (!is_closed(q, s)) cells[count++] = s % n_cells;
    }
    if (_PyBytes_Resize(&out, (Py_ssize_t)(count * 8)) < 0) return NULL;
    return out;
}

static PyObject *empty_bytes(void) { return PyBytes_FromStringAndSize(NULL, 0); }

/* Flat cells from the start to `goal_state` along the parents, as bytes of int64. */
static PyObject *read_path(Query *q, int64_t goal_state, int64_t n_cells) {
    if (goal_state < 0) return empty_bytes();
    const Node *nd = q->ws->node;
    int64_t count = 0;
    for (int64_t s = goal_state; s >= 0; s = nd[s].parent) count++;
    PyObject *out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(count * 8));
    if (out == NULL) return NULL;
    int64_t *cells = (int64_t *)PyBytes_AS_STRING(out);
    int64_t s = goal_state;
    for (int64_t k = count - 1; k >= 0; k--) {
        cells[k] = s % n_cells;
        s = nd[s].parent;
    }
    return out;
}

/* (path, length, zone_length, expanded, order, open) of a layered search. */
static PyObject *layered_result(Query *q, Outcome out, int64_t n_cells, int record_on) {
    const Workspace *ws = q->ws;
    double length = INFINITY, zone_length = INFINITY;
    if (out.found >= 0) {
        length = ws->node[out.found].g;
        zone_length = q->zone_mode ? ws->gz[out.found] : 0.0;
    }
    PyObject *path = read_path(q, out.found, n_cells);
    PyObject *order = record_on ? PyBytes_FromStringAndSize((const char *)ws->order,
                                                            (Py_ssize_t)(q->count * 8))
                                : empty_bytes();
    PyObject *open = record_on ? open_cells(q, n_cells) : empty_bytes();
    if (path == NULL || order == NULL || open == NULL) {
        Py_XDECREF(path);
        Py_XDECREF(order);
        Py_XDECREF(open);
        return NULL;
    }
    return Py_BuildValue("NddLNN", path, length, zone_length, (long long)out.expanded, order, open);
}

/* ------------------------------------------------------------------------ best-first search */

typedef struct {
    int64_t height, width, start, goal;
    int start_zone, goal_zone, cut;
    double w_g, w_h;
    int reopen, record, octile, deep_ties, exact;
} BestFirstArgs;

static inline double heuristic(int64_t di, int64_t dj, int octile) {
    return octile ? octile_distance(di, dj) : euclid(di, dj);
}

static Outcome best_first(Query *q, const uint8_t *classes, const BestFirstArgs *a) {
    Workspace *ws = q->ws;
    const int64_t height = a->height, width = a->width, n_cells = height * width;
    const int64_t layers = (a->start_zone && a->goal_zone) ? 2 : 1;
    const int zone_mode = q->zone_mode, exact = a->exact;
    Node *nd = ws->node;
    double *gz = ws->gz;
    Outcome out = {-1, 0, 0};
    const int64_t start = a->start, goal = a->goal;
    touch(q, start);
    nd[start].g = 0.0;
    if (zone_mode) gz[start] = 0.0;
    const int64_t gi = goal / width, gj = goal % width;
    const double h0 = heuristic(gi - start / width, gj - start % width, a->octile);
    if (push(q, 0.0, a->w_h * h0, 0.0, start) < 0) goto oom;
    while (q->size > 0) {
        const int64_t s = pop(q);
        if (is_closed(q, s)) continue; /* an outdated entry */
        const int64_t cell = s % n_cells;
        if (cell == goal) {
            out.found = s;
            break;
        }
        set_closed(q, s);
        out.expanded++;
        if (a->record && record(q, cell) < 0) goto oom;
        const int phase = phase_of(s, classes, n_cells, a->start_zone);
        const int64_t ci = cell / width, cj = cell % width;
        for (int k = 0; k < 8; k++) {
            const int64_t ni = ci + OFF_I[k], nj = cj + OFF_J[k];
            if (ni < 0 || nj < 0 || ni >= height || nj >= width) continue;
            const int64_t n = ni * width + nj;
            const int cn = classes[n];
            const int64_t t = step_target(phase, n, cn, a->goal_zone, layers, n_cells);
            if (t < 0) continue;
            const int diagonal = k >= 4;
            if (diagonal && !a->cut) {
                const int limit = corner_class_limit(phase, cn);
                if (classes[ci * width + nj] > limit || classes[ni * width + cj] > limit) continue;
            }
            const int penalised = zone_mode && (phase != 1 || cn == ZONE);
            const int da = diagonal ? 0 : 1, db = 1 - da;
            double ng, nz;
            if (exact) {
                ng = (double)(nd[s].ga + da) + (double)(nd[s].gb + db) * SQRT2;
                if (penalised)
                    nz = (double)(nd[s].za + da) + (double)(nd[s].zb + db) * SQRT2;
                else
                    nz = zone_mode ? gz[s] : 0.0;
            } else {
                const double step = diagonal ? SQRT2 : 1.0;
                ng = nd[s].g + step;
                nz = penalised ? gz[s] + step : (zone_mode ? gz[s] : 0.0);
            }
            touch(q, t);
            const int better = zone_mode ? (nz < gz[t] || (nz == gz[t] && ng < nd[t].g)) : ng < nd[t].g;
            if (!better) continue;
            if (is_closed(q, t)) {
                if (!a->reopen) continue;
                set_open(q, t);
            }
            nd[t].g = ng;
            if (zone_mode) gz[t] = nz;
            if (exact) {
                nd[t].ga = nd[s].ga + da;
                nd[t].gb = nd[s].gb + db;
            }
            if (exact && zone_mode) {
                nd[t].za = nd[s].za + (penalised ? da : 0);
                nd[t].zb = nd[s].zb + (penalised ? db : 0);
            }
            nd[t].parent = (int32_t)s;
            const int64_t ai = iabs(gi - ni), aj = iabs(gj - nj);
            double h, key;
            if (exact && a->octile) {
                /* h = (max - min) + min * sqrt(2) in counts; f from the summed counts */
                const int64_t ha = imax(ai, aj) - imin(ai, aj), hb = imin(ai, aj);
                h = (double)ha + (double)hb * SQRT2;
                key = (double)(nd[t].ga + ha) + (double)(nd[t].gb + hb) * SQRT2;
            } else {
                h = heuristic(ai, aj, a->octile);
                key = a->w_g * ng + a->w_h * h;
            }
            if (push(q, nz, key, a->deep_ties ? h : 0.0, t) < 0) goto oom;
        }
    }
    return out;
oom:
    out.failed = 1;
    return out;
}

/* ------------------------------------------------------------------------ Theta* */

static inline double zone_length(int64_t straight, int64_t diagonal) {
    return (double)straight + (double)diagonal * SQRT2;
}

/* The assumed shortcut of free state s to its parent is checked; without line of sight, the
 * best expanded 8-neighbour that may step into s becomes its parent (theta_star._settle). */
static void settle(Query *q, const uint8_t *classes, int64_t height, int64_t width, int64_t s,
                   int start_zone, int cut) {
    Workspace *ws = q->ws;
    const int64_t n_cells = height * width;
    const int64_t ci = s / width, cj = s % width;
    const int64_t p = ws->node[s].parent;
    if (line_clear(classes, width, p / width, p % width, ci, cj, FREE)) return;
    double best_g = INFINITY, best_z = INFINITY;
    int64_t best_p = -1;
    for (int k = 0; k < 8; k++) {
        const int64_t ni = ci + OFF_I[k], nj = cj + OFF_J[k];
        if (ni < 0 || nj < 0 || ni >= height || nj >= width) continue;
        const int64_t n = ni * width + nj;
        const int cn = classes[n];
        /* into a free cell one steps from a free cell (phase 1) or from the start's zone */
        if (!(cn == FREE || (cn == ZONE && start_zone)) || !is_closed(q, n)) continue;
        const int phase = phase_of(n, classes, n_cells, start_zone);
        const int diagonal = k >= 4;
        if (diagonal && !cut) {
            const int limit = corner_class_limit(phase, FREE);
            if (classes[ni * width + cj] > limit || classes[ci * width + nj] > limit) continue;
        }
        const double step = diagonal ? SQRT2 : 1.0;
        const double cand_g = ws->node[n].g + step;
        double cand_z = 0.0;
        if (q->zone_mode) {
            cand_z = ws->gz[n];
            if (phase != 1)
                cand_z = zone_length(ws->node[n].za + (diagonal ? 0 : 1), ws->node[n].zb + diagonal);
        }
        if (cand_z < best_z || (cand_z == best_z && cand_g < best_g)) {
            best_g = cand_g;
            best_z = cand_z;
            best_p = n;
        }
    }
    if (best_p < 0) return; /* cannot happen: the cell that reached s qualifies */
    ws->node[s].parent = (int32_t)best_p;
    ws->node[s].g = best_g;
    if (q->zone_mode) {
        ws->gz[s] = best_z;
        const int phase = phase_of(best_p, classes, n_cells, start_zone);
        const int diagonal = best_p / width != ci && best_p % width != cj;
        ws->node[s].za = ws->node[best_p].za + ((diagonal || phase == 1) ? 0 : 1);
        ws->node[s].zb = ws->node[best_p].zb + ((diagonal && phase != 1) ? 1 : 0);
    }
}

static Outcome theta_star(Query *q, const uint8_t *classes, int64_t height, int64_t width,
                          int64_t start, int64_t goal, int start_zone, int goal_zone, int cut,
                          int record_on) {
    Workspace *ws = q->ws;
    const int64_t n_cells = height * width;
    const int64_t layers = (start_zone && goal_zone) ? 2 : 1;
    const int zone_mode = q->zone_mode;
    Node *nd = ws->node;
    double *gz = ws->gz;
    Outcome out = {-1, 0, 0};
    touch(q, start);
    nd[start].g = 0.0;
    if (zone_mode) gz[start] = 0.0;
    const int64_t gi = goal / width, gj = goal % width;
    if (push(q, 0.0, euclid(gi - start / width, gj - start % width), 0.0, start) < 0) goto oom;
    while (q->size > 0) {
        const int64_t s = pop(q);
        if (is_closed(q, s)) continue;
        const int64_t cell = s % n_cells;
        if (is_unverified(q, s)) {
            settle(q, classes, height, width, s, start_zone, cut);
            set_unverified(q, s, 0);
        }
        if (cell == goal) {
            out.found = s;
            break;
        }
        set_closed(q, s);
        out.expanded++;
        if (record_on && record(q, cell) < 0) goto oom;
        const int phase = phase_of(s, classes, n_cells, start_zone);
        const int64_t ci = cell / width, cj = cell % width;
        const int64_t p = nd[s].parent;
        /* the grandparent shortcut applies only between free cells (phase 1 on both ends) */
        const int p_free = p >= 0 && p < n_cells && classes[p] == FREE && phase == 1;
        const int64_t pi = p >= 0 ? p / width : 0, pj = p >= 0 ? p % width : 0;
        for (int k = 0; k < 8; k++) {
            const int64_t ni = ci + OFF_I[k], nj = cj + OFF_J[k];
            if (ni < 0 || nj < 0 || ni >= height || nj >= width) continue;
            const int64_t n = ni * width + nj;
            const int cn = classes[n];
            const int64_t t = step_target(phase, n, cn, goal_zone, layers, n_cells);
            if (t < 0) continue;
            touch(q, t);
            if (is_closed(q, t)) continue;
            const int diagonal = k >= 4;
            if (diagonal && !cut) {
                const int limit = corner_class_limit(phase, cn);
                if (classes[ci * width + nj] > limit || classes[ni * width + cj] > limit) continue;
            }
            const int lazy = p_free && cn == FREE;
            int penalised = 0;
            int64_t new_parent;
            double ng, nz;
            if (lazy) {
                new_parent = p;
                ng = nd[p].g + euclid(ni - pi, nj - pj);
                nz = zone_mode ? gz[p] : 0.0;
            } else {
                new_parent = s;
                ng = nd[s].g + (diagonal ? SQRT2 : 1.0);
                penalised = zone_mode && (phase != 1 || cn == ZONE);
                if (penalised)
                    nz = zone_length(nd[s].za + (diagonal ? 0 : 1), nd[s].zb + diagonal);
                else
                    nz = zone_mode ? gz[s] : 0.0;
            }
            const int better = zone_mode ? (nz < gz[t] || (nz == gz[t] && ng < nd[t].g)) : ng < nd[t].g;
            if (!better) continue;
            nd[t].g = ng;
            if (zone_mode) {
                gz[t] = nz;
                if (lazy) {
                    nd[t].za = nd[p].za;
                    nd[t].zb = nd[p].zb;
                } else {
                    nd[t].za = nd[s].za + ((penalised && !diagonal) ? 1 : 0);
                    nd[t].zb = nd[s].zb + ((penalised && diagonal) ? 1 : 0);
                }
            }
            nd[t].parent = (int32_t)new_parent;
            set_unverified(q, t, lazy);
            const double h = euclid(gi - ni, gj - nj);
            if (push(q, nz, ng + h, h, t) < 0) goto oom;
        }
    }
    return out;
oom:
    out.failed = 1;
    return out;
}

/* ------------------------------------------------------------------------ recorded JPS */

typedef struct {
    const uint8_t *grid;
    int64_t height, width;
    int cut;
} Jgrid;

static inline int jfree(const Jgrid *m, int64_t i, int64_t j) {
    return 0 <= i && i < m->height && 0 <= j && j < m->width && m->grid[i * m->width + j] == FREE;
}

static inline int can_step(const Jgrid *m, int64_t i, int64_t j, int64_t di, int64_t dj) {
    if (!jfree(m, i + di, j + dj)) return 0;
    if (di != 0 && dj != 0 && !m->cut) return jfree(m, i + di, j) && jfree(m, i, j + dj);
    return 1;
}

static int forced(const Jgrid *m, int64_t i, int64_t j, int64_t di, int64_t dj) {
    if (di != 0 && dj != 0) {
        if (!m->cut) return 0;
        return (!jfree(m, i - di, j) && jfree(m, i - di, j + dj)) ||
               (!jfree(m, i, j - dj) && jfree(m, i + di, j - dj));
    }
    const int64_t a = di == 0 ? 1 : 0, b = di == 0 ? 0 : 1;
    for (int64_t sign = 1; sign >= -1; sign -= 2) {
        const int64_t si = sign * a, sj = sign * b;
        if (m->cut) {
            if (!jfree(m, i + si, j + sj) && jfree(m, i + si + di, j + sj + dj)) return 1;
        } else if (jfree(m, i + si, j + sj) && !jfree(m, i + si - di, j + sj - dj)) {
            return 1;
        }
    }
    return 0;
}

static int64_t jump_straight(const Jgrid *m, int64_t i, int64_t j, int64_t di, int64_t dj,
                             int64_t gi, int64_t gj) {
    for (;;) {
        if (!can_step(m, i, j, di, dj)) return -1;
        i += di;
        j += dj;
        if ((i == gi && j == gj) || forced(m, i, j, di, dj)) return i * m->width + j;
    }
}

static int64_t jump(const Jgrid *m, int64_t i, int64_t j, int64_t di, int64_t dj, int64_t gi,
                    int64_t gj) {
    if (di == 0 || dj == 0) return jump_straight(m, i, j, di, dj, gi, gj);
    for (;;) {
        if (!can_step(m, i, j, di, dj)) return -1;
        i += di;
        j += dj;
        if ((i == gi && j == gj) || forced(m, i, j, di, dj)) return i * m->width + j;
        /* a diagonal run stops where either straight run from it finds a jump point */
        if (jump_straight(m, i, j, di, 0, gi, gj) >= 0) return i * m->width + j;
        if (jump_straight(m, i, j, 0, dj, gi, gj) >= 0) return i * m->width + j;
    }
}

/* Pruned successor directions of a jump point entered in direction (di, dj); returns their
 * number, written to out[k][0..1]. */
static int directions(const Jgrid *m, int64_t i, int64_t j, int64_t di, int64_t dj,
                      int64_t out[8][2]) {
    int n = 0;
    if (di == 0 && dj == 0) {
        for (int64_t a = -1; a <= 1; a++)
            for (int64_t b = -1; b <= 1; b++)
                if (a != 0 || b != 0) {
                    out[n][0] = a;
                    out[n][1] = b;
                    n++;
                }
        return n;
    }
    if (di != 0 && dj != 0) {
        out[0][0] = di, out[0][1] = 0;
        out[1][0] = 0, out[1][1] = dj;
        out[2][0] = di, out[2][1] = dj;
        n = 3;
        if (m->cut) {
            if (!jfree(m, i - di, j)) {
                out[n][0] = -di, out[n][1] = dj;
                n++;
            }
            if (!jfree(m, i, j - dj)) {
                out[n][0] = di, out[n][1] = -dj;
                n++;
            }
        }
        return n;
    }
    out[0][0] = di, out[0][1] = dj;
    n = 1;
    const int64_t a = di == 0 ? 1 : 0, b = di == 0 ? 0 : 1;
    for (int64_t sign = 1; sign >= -1; sign -= 2) {
        const int64_t si = sign * a, sj = sign * b;
        if (m->cut) {
            if (!jfree(m, i + si, j + sj) && jfree(m, i + si + di, j + sj + dj)) {
                out[n][0] = si + di, out[n][1] = sj + dj;
                n++;
            }
        } else if (jfree(m, i + si, j + sj) && !jfree(m, i + si - di, j + sj - dj)) {
            out[n][0] = si, out[n][1] = sj;
            out[n + 1][0] = si + di, out[n + 1][1] = sj + dj;
            n += 2;
        }
    }
    return n;
}

static inline int64_t sign_of(int64_t x) { return (x > 0) - (x < 0); }

static Outcome recorded_jps(Query *q, const Jgrid *m, int64_t start, int64_t goal, int record_on) {
    Workspace *ws = q->ws;
    const int64_t width = m->width;
    Node *nd = ws->node;
    Outcome out = {-1, 0, 0};
    touch(q, start);
    nd[start].g = 0.0;
    const int64_t gi = goal / width, gj = goal % width;
    if (push(q, 0.0, octile_distance(gi - start / width, gj - start % width), 0.0, start) < 0)
        goto oom;
    while (q->size > 0) {
        const int64_t s = pop(q);
        if (is_closed(q, s)) continue;
        if (s == goal) {
            out.found = s;
            break;
        }
        set_closed(q, s);
        out.expanded++;
        if (record_on && record(q, s) < 0) goto oom;
        const int64_t ci = s / width, cj = s % width;
        int64_t di = 0, dj = 0;
        if (nd[s].parent >= 0) {
            di = sign_of(ci - nd[s].parent / width);
            dj = sign_of(cj - nd[s].parent % width);
        }
        int64_t dirs[8][2];
        const int n_dirs = directions(m, ci, cj, di, dj, dirs);
        for (int k = 0; k < n_dirs; k++) {
            const int64_t t = jump(m, ci, cj, dirs[k][0], dirs[k][1], gi, gj);
            if (t < 0) continue;
            const int64_t ji = t / width, jj = t % width;
            touch(q, t);
            if (is_closed(q, t)) continue;
            const int64_t steps = imax(iabs(ji - ci), iabs(jj - cj));
            const int diagonal = ji != ci && jj != cj;
            const int64_t na = nd[s].ga + (diagonal ? 0 : steps);
            const int64_t nb = nd[s].gb + (diagonal ? steps : 0);
            const double ng = (double)na + (double)nb * SQRT2;
            if (ng < nd[t].g) {
                nd[t].g = ng;
                nd[t].ga = (int32_t)na;
                nd[t].gb = (int32_t)nb;
                nd[t].parent = (int32_t)s;
                const int64_t ai = iabs(gi - ji), aj = iabs(gj - jj);
                const int64_t ha = imax(ai, aj) - imin(ai, aj), hb = imin(ai, aj);
                const double h = (double)ha + (double)hb * SQRT2;
                const double key = (double)(na + ha) + (double)(nb + hb) * SQRT2;
                if (push(q, 0.0, key, h, t) < 0) goto oom;
            }
        }
    }
    return out;
oom:
    out.failed = 1;
    return out;
}

/* The path through the jump points, filled in cell by cell, as bytes of int64. */
static PyObject *jps_path(Query *q, int64_t found, int64_t width) {
    if (found < 0) return empty_bytes();
    const Node *nd = q->ws->node;
    int64_t count = 1;
    for (int64_t s = found; nd[s].parent >= 0; s = nd[s].parent) {
        const int64_t p = nd[s].parent;
        count += imax(iabs(s / width - p / width), iabs(s % width - p % width));
    }
    PyObject *out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(count * 8));
    if (out == NULL) return NULL;
    int64_t *path = (int64_t *)PyBytes_AS_STRING(out);
    int64_t k = count - 1, s = found;
    path[k] = s;
    while (nd[s].parent >= 0) {
        const int64_t p = nd[s].parent;
        int64_t si = s / width, sj = s % width;
        const int64_t di = sign_of(p / width - si), dj = sign_of(p % width - sj);
        const int64_t steps = imax(iabs(p / width - si), iabs(p % width - sj));
        for (int64_t r = 0; r < steps; r++) {
            si += di;
            sj += dj;
            path[--k] = si * width + sj;
        }
        s = p;
    }
    return out;
}

/* ------------------------------------------------------------------------ Python */

/* Reads a C-contiguous 2-D grid of bytes and two flat cells on it; 0, or -1 with an error. */
static int read_grid(PyObject *grid, Py_buffer *view, int64_t *height, int64_t *width,
                     long long start, long long goal) {
    if (PyObject_GetBuffer(grid, view, PyBUF_C_CONTIGUOUS | PyBUF_ND) < 0) return -1;
    if (view->ndim != 2 || view->itemsize != 1 || view->shape[0] < 1 || view->shape[1] < 1) {
        PyErr_SetString(PyExc_ValueError, "grid must be a non-empty C-contiguous 2-D array of bytes");
        PyBuffer_Release(view);
        return -1;
    }
    *height = view->shape[0];
    *width = view->shape[1];
    const int64_t n = *height * *width;
    /* two layers of int32 states */
    if (n >= ((int64_t)1 << 30)) {
        PyErr_Format(PyExc_ValueError, "a %lldx%lld grid is too large to search",
                     (long long)*height, (long long)*width);
        PyBuffer_Release(view);
        return -1;
    }
    if (start < 0 || start >= n || goal < 0 || goal >= n) {
        PyErr_SetString(PyExc_ValueError, "start and goal must be cells of the grid");
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static PyObject *Workspace_best_first(Workspace *self, PyObject *args) {
    PyObject *grid;
    long long start, goal;
    BestFirstArgs a;
    if (!PyArg_ParseTuple(args, "OLLpppddppppp", &grid, &start, &goal, &a.start_zone,
                          &a.goal_zone, &a.cut, &a.w_g, &a.w_h, &a.reopen, &a.record, &a.octile,
                          &a.deep_ties, &a.exact))
        return NULL;
    /* the argument order of best_first.best_first_search: corner_cutting comes before w_g */
    Py_buffer view;
    if (read_grid(grid, &view, &a.height, &a.width, start, goal) < 0) return NULL;
    a.start = start;
    a.goal = goal;
    const int64_t n_cells = a.height * a.width;
    const int zone_mode = a.start_zone || a.goal_zone;
    const int64_t n_states = n_cells * ((a.start_zone && a.goal_zone) ? 2 : 1);
    Query q = {self, 0, zone_mode, 0, 0};
    Outcome out = {-1, 0, 1};
    int ok;
    Py_BEGIN_ALLOW_THREADS
    ok = begin_query(self, n_states, zone_mode) == 0;
    if (ok) {
        q.cur = self->stamp << 2;
        out = best_first(&q, (const uint8_t *)view.buf, &a);
    }
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (!ok || out.failed)
        PyErr_NoMemory();
    else
        result = layered_result(&q, out, n_cells, a.record);
    PyBuffer_Release(&view);
    return result;
}

static PyObject *Workspace_theta_star(Workspace *self, PyObject *args) {
    PyObject *grid;
    long long start, goal;
    int start_zone, goal_zone, cut, record_on;
    if (!PyArg_ParseTuple(args, "OLLpppp", &grid, &start, &goal, &start_zone, &goal_zone, &cut,
                          &record_on))
        return NULL;
    Py_buffer view;
    int64_t height, width;
    if (read_grid(grid, &view, &height, &width, start, goal) < 0) return NULL;
    const int64_t n_cells = height * width;
    const int zone_mode = start_zone || goal_zone;
    const int64_t n_states = n_cells * ((start_zone && goal_zone) ? 2 : 1);
    Query q = {self, 0, zone_mode, 0, 0};
    Outcome out = {-1, 0, 1};
    int ok;
    Py_BEGIN_ALLOW_THREADS
    ok = begin_query(self, n_states, zone_mode) == 0;
    if (ok) {
        q.cur = self->stamp << 2;
        out = theta_star(&q, (const uint8_t *)view.buf, height, width, start, goal, start_zone,
                         goal_zone, cut, record_on);
    }
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (!ok || out.failed)
        PyErr_NoMemory();
    else
        result = layered_result(&q, out, n_cells, record_on);
    PyBuffer_Release(&view);
    return result;
}

static PyObject *Workspace_jump_points(Workspace *self, PyObject *args) {
    PyObject *grid;
    long long start, goal;
    int cut, record_on;
    if (!PyArg_ParseTuple(args, "OLLpp", &grid, &start, &goal, &cut, &record_on)) return NULL;
    Py_buffer view;
    int64_t height, width;
    if (read_grid(grid, &view, &height, &width, start, goal) < 0) return NULL;
    const int64_t n_cells = height * width;
    Query q = {self, 0, 0, 0, 0};
    const Jgrid m = {(const uint8_t *)view.buf, height, width, cut};
    Outcome out = {-1, 0, 1};
    int ok;
    Py_BEGIN_ALLOW_THREADS
    ok = begin_query(self, n_cells, 0) == 0;
    if (ok) {
        q.cur = self->stamp << 2;
        out = recorded_jps(&q, &m, start, goal, record_on);
    }
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (!ok || out.failed) {
        PyErr_NoMemory();
    } else {
        const double length = out.found >= 0 ? self->node[out.found].g : INFINITY;
        PyObject *path = jps_path(&q, out.found, width);
        PyObject *order = record_on ? PyBytes_FromStringAndSize((const char *)self->order,
                                                                (Py_ssize_t)(q.count * 8))
                                    : empty_bytes();
        PyObject *open = record_on ? open_cells(&q, n_cells) : empty_bytes();
        if (path == NULL || order == NULL || open == NULL) {
            Py_XDECREF(path);
            Py_XDECREF(order);
            Py_XDECREF(open);
        } else {
            result = Py_BuildValue("NdLNN", path, length, (long long)out.expanded, order, open);
        }
    }
    PyBuffer_Release(&view);
    return result;
}

static void Workspace_dealloc(Workspace *self) {
    free(self->node);
    free(self->gz);
    free(self->heap);
    free(self->order);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *Workspace_get_stamp(Workspace *self, void *closure) {
    (void)closure;
    return PyLong_FromUnsignedLong(self->stamp);
}

static int Workspace_set_stamp(Workspace *self, PyObject *value, void *closure) {
    (void)closure;
    if (value == NULL) {
        PyErr_SetString(PyExc_TypeError, "the stamp cannot be deleted");
        return -1;
    }
    const unsigned long v = PyLong_AsUnsignedLong(value);
    if (PyErr_Occurred()) return -1;
    if (v >= STAMP_LIMIT) {
        PyErr_SetString(PyExc_ValueError, "the stamp must be below 2**30 - 1");
        return -1;
    }
    self->stamp = (uint32_t)v;
    return 0;
}

static PyObject *Workspace_get_states(Workspace *self, void *closure) {
    (void)closure;
    return PyLong_FromLongLong((long long)self->n_node);
}

static PyMethodDef Workspace_methods[] = {
    {"best_first", (PyCFunction)Workspace_best_first, METH_VARARGS,
     "best_first(grid, start, goal, start_zone, goal_zone, corner_cutting, w_g, w_h, reopen,\n"
     "record, octile, deep_ties, exact)\n--\n\n"
     "best_first.best_first_search; the arrays come back as bytes of int64."},
    {"theta_star", (PyCFunction)Workspace_theta_star, METH_VARARGS,
     "theta_star(grid, start, goal, start_zone, goal_zone, corner_cutting, record)\n--\n\n"
     "theta_star.theta_star_search; the arrays come back as bytes of int64."},
    {"jump_points", (PyCFunction)Workspace_jump_points, METH_VARARGS,
     "jump_points(grid, start, goal, corner_cutting, record)\n--\n\n"
     "recorded_jps.jump_point_search; the arrays come back as bytes of int64."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Workspace_getset[] = {
    {"stamp", (getter)Workspace_get_stamp, (setter)Workspace_set_stamp,
     "The stamp of the latest query (1 .. 2**30 - 2); the marks are cleared when it wraps.", NULL},
    {"states", (getter)Workspace_get_states, NULL, "States the workspace has room for.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject WorkspaceType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "dronenav.planning._kernels._search.Workspace",
    .tp_doc = PyDoc_STR("Search memory kept between queries; use one per thread."),
    .tp_basicsize = sizeof(Workspace),
    .tp_itemsize = 0,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_dealloc = (destructor)Workspace_dealloc,
    .tp_methods = Workspace_methods,
    .tp_getset = Workspace_getset,
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT,
    .m_name = "dronenav.planning._kernels._search",
    .m_doc = "The planners' search kernels in C: best-first, Theta*, recorded jump point search.",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__search(void) {
    if (PyType_Ready(&WorkspaceType) < 0) return NULL;
    PyObject *module = PyModule_Create(&module_def);
    if (module == NULL) return NULL;
    Py_INCREF(&WorkspaceType);
    if (PyModule_AddObject(module, "Workspace", (PyObject *)&WorkspaceType) < 0) {
        Py_DECREF(&WorkspaceType);
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
