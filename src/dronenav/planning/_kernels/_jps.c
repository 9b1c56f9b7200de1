/*
 * Jump point search over bit-packed occupancy rows and columns: the compiled core of
 * dronenav.planning.grid_path. See jps.py beside this file for the algorithm, the packed
 * layout and the successor table; this file is that description in C, compiled when the
 * package is installed, so that no call ever waits for a compiler.
 *
 * One Workspace per thread holds the search memory between calls: node state validated by a
 * per-call stamp (never cleared, so untouched memory is never paged in), the packed grid, the
 * open list and the successor buffers. The search runs without the GIL; the path is built as
 * a list of (row, col) tuples with the GIL held.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define HAVE_SSE2 1
#endif

#if defined(_MSC_VER)
#define restrict __restrict
#include <intrin.h>
static inline int64_t ctz64(uint64_t x) { unsigned long i; _BitScanForward64(&i, x); return (int64_t)i; }
static inline int64_t clz64(uint64_t x) { unsigned long i; _BitScanReverse64(&i, x); return 63 - (int64_t)i; }
#define PREFETCH(p) _mm_prefetch((const char *)(p), _MM_HINT_T0)
#else
static inline int64_t ctz64(uint64_t x) { return (int64_t)__builtin_ctzll(x); }
static inline int64_t clz64(uint64_t x) { return (int64_t)__builtin_clzll(x); }
#define PREFETCH(p) __builtin_prefetch((p), 0, 3)
#endif

#define PAD 2        /* blocked words on each side of a packed line */
#define START 8      /* arrival "direction" of the start node: search all eight */
#define ARITY 8      /* children per heap node: one aligned group of 64 bytes, a cache line */
#define HEAP0 (ARITY - 1)
#define TABLE_SIZE (9 * 512)

static const double SQRT2 = 1.4142135623730951;
static const double OCT = 0.41421356237309515; /* SQRT2 - 1 */

/* (dr, dc) of direction k; k = 3 * (dr + 1) + (dc + 1), minus one past the centre. */
static const int64_t DIR_R[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
static const int64_t DIR_C[8] = {-1, 0, 1, -1, 1, -1, 0, 1};

typedef struct {
    double g;     /* cost from the start, cells */
    int64_t meta; /* stamp << 32 | parent << 1 | closed */
} Node;

typedef struct {
    PyObject_HEAD
    Node *state;
    int64_t state_len;
    int64_t stamp;
    int64_t *heap_mem; /* heap: heap_mem from an ARITY-word boundary */
    int64_t heap_len;
    uint64_t *bits; /* the packed grid, then its forward and backward jump masks */
    int64_t bits_len;
    int64_t *buf; /* 4 x buf_len */
    double *gbuf; /* 2 x buf_len */
    int64_t buf_len;
    PyObject **ints; /* the Python ints 0 .. ints_len - 1, for path cells */
    int64_t ints_len;
    int64_t table[2][TABLE_SIZE]; /* successor tables: [corner cutting] */
} Workspace;

typedef struct {
    int64_t rows, cols, w0, w1, base1, total, shift;
} Layout;

static Layout layout_of(int64_t rows, int64_t cols) {
    Layout lay;
    lay.rows = rows;
    lay.cols = cols;
    lay.w0 = ((cols + 63) >> 6) + 2 * PAD;
    lay.w1 = ((rows + 63) >> 6) + 2 * PAD;
    lay.base1 = (rows + 2) * lay.w0;
    lay.total = lay.base1 + (cols + 2) * lay.w1;
    int64_t shift = 0;
    int64_t c = cols - 1 > 1 ? cols - 1 : 1;
    while (c) {
        shift++;
        c >>= 1;
    }
    lay.shift = shift;
    return lay;
}

/* ------------------------------------------------------------------------------- packing */

/* The 8 bytes of x, each 0 or 1, as the bits of one byte (byte i -> bit i). */
static inline uint64_t gather8(uint64_t x) { return (x * 0x0102040810204080ULL) >> 56; }

/* Transposes the 64 x 64 bit matrix a (bit j of a[i] is row i, column j), in place: blocks of
 * 32, 16, ... 1 rows and columns swap across the diagonal (Hacker's Delight, 7-3). */
static inline void transpose64(uint64_t *a) {
    uint64_t m = 0x00000000FFFFFFFFULL;
    for (int j = 32; j != 0; j >>= 1, m ^= m << j) {
        for (int k = 0; k < 64; k = ((k | j) + 1) & ~j) {
            const uint64_t t = ((a[k] >> j) ^ a[k | j]) & m;
            a[k | j] ^= t;
            a[k] ^= t << j;
        }
    }
}

/* Packs the rows x cols grid of bytes (non-zero = blocked) into bits, as jps.py describes. */
static void pack(const uint8_t *grid, const Layout *lay, uint64_t *bits) {
    const int64_t rows = lay->rows, cols = lay->cols, w0 = lay->w0, w1 = lay->w1;
    memset(bits, 0xFF, (size_t)lay->total * 8);
    uint8_t *row_bytes = (uint8_t *)bits;
    const int64_t full = cols >> 3;
    for (int64_t r = 0; r < rows; r++) {
        const uint8_t *src = grid + r * cols;
        uint8_t *dst = row_bytes + ((r + 1) * w0 + PAD) * 8;
        int64_t k = 0;
#ifdef HAVE_SSE2
        /* 16 cells at a time: a byte compare with zero and its sign bits */
        const __m128i zero = _mm_setzero_si128();
        for (; 2 * k + 1 < full; k += 2) {
            const __m128i x = _mm_loadu_si128((const __m128i *)(src + 8 * k));
            const int free = _mm_movemask_epi8(_mm_cmpeq_epi8(x, zero));
            const uint16_t blocked = (uint16_t)~free;
            memcpy(dst + k, &blocked, 2);
        }
#endif
        for (; k < full; k++) {
            uint64_t x;
            memcpy(&x, src + 8 * k, 8);
            /* any non-zero byte as 1: fold its bits into its lowest one */
            x |= x >> 4;
            x |= x >> 2;
            x |= x >> 1;
            x &= 0x0101010101010101ULL;
            dst[k] = (uint8_t)gather8(x);
        }
        if (cols & 7) {
            uint8_t b = 0xFF;
            for (int64_t c = full * 8; c < cols; c++)
                if (!src[c]) b &= (uint8_t)~(1u << (c & 7));
            dst[full] = b;
        }
    }
    /* Columns: 64 x 64 blocks of the row words, transposed. Rows past the edge read as blocked. */
    const uint64_t *row_words = bits;
    uint64_t *col_words = bits + lay->base1;
    const int64_t rwords = (rows + 63) >> 6, cwords = (cols + 63) >> 6;
    uint64_t a[64];
    for (int64_t rb = 0; rb < rwords; rb++) {
        for (int64_t cw = 0; cw < cwords; cw++) {
            for (int64_t i = 0; i < 64; i++) {
                const int64_t r = rb * 64 + i;
                a[i] = r < rows ? row_words[(r + 1) * w0 + PAD + cw] : ~0ULL;
            }
            transpose64(a);
            for (int64_t j = 0; j < 64; j++) {
                const int64_t c = cw * 64 + j;
                if (c >= cols) break;
                col_words[(c + 1) * w1 + PAD + rb] = a[j];
            }
        }
    }
}

/*
 * The jump masks of the packed grid: for each word of each line, the cells where a jump in
 * that direction along the line stops (blocked, or a jump point by the corner rule), one array
 * for jumps towards higher indices (fwd) and one towards lower (bwd), in the layout of bits.
 * A jump then reads one word per 64 cells instead of seven.
 */
static void jump_masks(const uint64_t *restrict bits, const Layout *lay, int cut,
                       uint64_t *restrict fwd, uint64_t *restrict bwd) {
    const int64_t parts[2][3] = {{0, lay->rows, lay->w0}, {lay->base1, lay->cols, lay->w1}};
    for (int part = 0; part < 2; part++) {
        const int64_t base = parts[part][0], lines = parts[part][1], W = parts[part][2];
        for (int64_t k = 0; k < W; k++) { /* the border lines: all blocked */
            fwd[base + k] = bwd[base + k] = ~0ULL;
            fwd[base + (lines + 1) * W + k] = bwd[base + (lines + 1) * W + k] = ~0ULL;
        }
        for (int64_t line = 1; line <= lines; line++) {
            const int64_t L = base + line * W;
            const uint64_t *restrict up = bits + L - W, *restrict cur = bits + L,
                                     *restrict dn = bits + L + W;
            uint64_t *restrict f = fwd + L, *restrict b = bwd + L;
            f[0] = b[0] = f[W - 1] = b[W - 1] = ~0ULL;
            for (int64_t i = 1; i < W - 1; i++) {
                const uint64_t u = up[i], d = dn[i];
                const uint64_t u_lo = (u << 1) | (up[i - 1] >> 63), d_lo = (d << 1) | (dn[i - 1] >> 63);
                const uint64_t u_hi = (u >> 1) | (up[i + 1] << 63), d_hi = (d >> 1) | (dn[i + 1] << 63);
                if (cut) {
                    f[i] = cur[i] | (u & ~u_hi) | (d & ~d_hi);
                    b[i] = cur[i] | (u & ~u_lo) | (d & ~d_lo);
                } else {
                    f[i] = cur[i] | (~u & u_lo) | (~d & d_lo);
                    b[i] = cur[i] | (~u & u_hi) | (~d & d_hi);
                }
            }
        }
    }
}

/* ------------------------------------------------------------------------------- search */

/*
 * Jump from cell p of the line whose words start at L in direction d (+1 / -1). Returns the
 * jump point's index on the line, or -1 at a dead end. gp is the goal's index on this line
 * (-1 when the goal is not on it); m is all ones with corner cutting, else 0.
 */
static inline int64_t scan(const uint64_t *bits, const uint64_t *stops, int64_t L, int64_t p,
                           int64_t d, int64_t gp) {
    int64_t x = p + d;
    int64_t w = L + (x >> 6) + PAD;
    uint64_t mask = d > 0 ? ~0ULL << (x & 63) : (2ULL << (x & 63)) - 1;
    uint64_t hit;
    for (;;) {
        hit = stops[w] & mask;
        if (hit) break;
        w += d;
        mask = ~0ULL;
    }
    if (d > 0) {
        x = (w - L - PAD) * 64 + ctz64(hit);
        if (p < gp && gp <= x) return gp;
    } else {
        x = (w - L - PAD) * 64 + 63 - clz64(hit);
        if (x < gp && gp < p) return gp;
    }
    if ((bits[w] >> (x & 63)) & 1) return -1;
    return x;
}

/* The 3 x 3 block around (r, c), row by row from the top, 3 bits a row (1 = blocked). */
static inline int64_t neighbourhood(const uint64_t *bits, int64_t w0, int64_t r, int64_t c) {
    const int64_t off = (c - 1) & 63;
    int64_t wi = r * w0 + ((c - 1) >> 6) + PAD;
    int64_t nb = 0;
    for (int q = 0; q < 3; q++) {
        const uint64_t lo = bits[wi] >> off;
        nb |= (int64_t)((lo | ((bits[wi + 1] << 1) << (63 - off))) & 7) << (3 * q);
        wi += w0;
    }
    return nb;
}

/* Whether cell (y, x) is blocked; one step past the edge reads as blocked. */
static inline int blocked_at(const uint64_t *bits, int64_t w0, int64_t y, int64_t x) {
    return (int)((bits[(y + 1) * w0 + (x >> 6) + PAD] >> (x & 63)) & 1);
}

/* Puts key in the heap's hole at position i, moving parents down until it has its place. */
static inline void heap_rise(int64_t *heap, int64_t i, int64_t key) {
    while (i > HEAP0) {
        const int64_t pi = i / ARITY + ARITY - 2;
        if (heap[pi] <= key) break;
        heap[i] = heap[pi];
        i = pi;
    }
    heap[i] = key;
}

typedef struct {
    int64_t count; /* jump points on the path (0: unreachable, -1: the heap ran out of room) */
    int64_t cells; /* cells on the path */
    int64_t popped;
    int64_t inter;
} Outcome;

static Outcome search(const uint64_t *bits, const Layout *lay, int64_t sr, int64_t sc,
                      int64_t gr, int64_t gc, const int64_t *table, int cut, Node *state,
                      int64_t stamp, int64_t *heap, int64_t heap_len, int64_t *buf,
                      double *gbuf, int64_t buf_len) {
    const int64_t R = lay->rows, C = lay->cols, W0 = lay->w0, W1 = lay->w1;
    const int64_t base1 = lay->base1, sh = lay->shift;
    const uint64_t *const fwd = bits + lay->total, *const bwd = bits + 2 * lay->total;
    int64_t *const b0 = buf, *const b1 = buf + buf_len, *const b2 = buf + 2 * buf_len,
                   *const b3 = buf + 3 * buf_len;
    double *const g0 = gbuf, *const g1 = gbuf + buf_len;
    const int64_t cmask = ((int64_t)1 << sh) - 1;
    int64_t cellbits = 1;
    while (((int64_t)1 << cellbits) < (R << sh)) cellbits++;
    int64_t ib = 1;
    while ((double)((int64_t)1 << ib) < 1.5 * (double)(R * C + R + C) + 2.0) ib++;
    const double scale = (double)((int64_t)1 << (62 - cellbits - ib)); /* fixed-point f */
    const int64_t kmask = ((int64_t)1 << cellbits) - 1;
    const int64_t st = stamp << 32;
    const int64_t s = (sr << sh) | sc, t = (gr << sh) | gc;
    const int64_t cap = heap_len - HEAP0;
    Outcome out = {0, 0, 0, 0};
    state[s].g = 0.0;
    state[s].meta = st | (s << 1);
    heap[HEAP0] = s;
    int64_t n = 1, top = 0; /* heap entries; entries on the stack of nodes as cheap as the minimum */
    int64_t goal_q = -1;    /* quantised f of the goal once it was taken off the heap */
    double g_goal = INFINITY;
    int64_t fq = 0;
    for (;;) {
        int64_t key;
        if (top > 0) {
            key = heap[HEAP0 + cap - top];
            top--;
        } else if (n > 0) {
            key = heap[HEAP0];
            n--;
            const int64_t end = HEAP0 + n;
            const int64_t last = heap[end];
            heap[end] = INT64_MAX; /* slots past the end read as +infinity */
            /* Bottom-up: move the hole down to a leaf along the smaller children (no test
             * against `last`, which came from the bottom and mostly belongs there), then let
             * `last` rise from it. Every group of siblings is read whole, without branches. */
            int64_t i = HEAP0;
            for (;;) {
                const int64_t ch = ARITY * (i - ARITY + 2);
                if (ch >= end) break;
                const int64_t a0 = heap[ch], a1 = heap[ch + 1], a2 = heap[ch + 2], a3 = heap[ch + 3];
                const int64_t i01 = a1 < a0 ? ch + 1 : ch, m01 = a1 < a0 ? a1 : a0;
                const int64_t i23 = a3 < a2 ? ch + 3 : ch + 2, m23 = a3 < a2 ? a3 : a2;
                const int64_t a4 = heap[ch + 4], a5 = heap[ch + 5], a6 = heap[ch + 6], a7 = heap[ch + 7];
                const int64_t i45 = a5 < a4 ? ch + 5 : ch + 4, m45 = a5 < a4 ? a5 : a4;
                const int64_t i67 = a7 < a6 ? ch + 7 : ch + 6, m67 = a7 < a6 ? a7 : a6;
                const int64_t iA = m23 < m01 ? i23 : i01, mA = m23 < m01 ? m23 : m01;
                const int64_t iB = m67 < m45 ? i67 : i45, mB = m67 < m45 ? m67 : m45;
                heap[i] = mB < mA ? mB : mA;
                i = mB < mA ? iB : iA;
            }
            heap_rise(heap, i, last);
            PREFETCH(&state[heap[HEAP0] & kmask]); /* the next node's state, likely a miss */
        } else {
            break;
        }
        const int64_t u = key & kmask;
        const int64_t meta = state[u].meta;
        if (meta & 1) continue;
        const double gu = state[u].g;
        const int64_t r = u >> sh, c = u & cmask;
        int64_t ar = llabs(gr - r), ac = llabs(gc - c);
        const double fu = gu + (double)(ar > ac ? ar : ac) + OCT * (double)(ar < ac ? ar : ac);
        fq = (int64_t)(fu * scale);
        if (u != s && fq != key >> cellbits) continue; /* superseded, or expanded on a walk */
        if (goal_q >= 0) {
            /* The goal is closed; only a node whose exact f beats it can still help (its
             * quantised key may equal the goal's), and none can once keys exceed the goal's. */
            if (fq > goal_q) break;
            if (fu >= g_goal - 1e-9) continue;
        }
        state[u].meta = meta | 1;
        if (u == t) {
            goal_q = fq;
            g_goal = gu;
            continue;
        }
        out.popped++;
        const int64_t p = (meta >> 1) & 0x7FFFFFFF;
        int64_t a;
        if (p == u) {
            a = START;
        } else {
            const int64_t pr = p >> sh, pc = p & cmask;
            a = 3 * ((r > pr) - (r < pr) + 1) + (c > pc) - (c < pc) + 1;
            if (a > 4) a--;
        }
        int64_t todo = table[a * 512 + neighbourhood(bits, W0, r, c)] & 255;
        int64_t ns = 0;
        while (todo) {
            const int64_t k = ctz64((uint64_t)todo);
            todo &= todo - 1;
            const int64_t dr = DIR_R[k], dc = DIR_C[k];
            int64_t yr = r, xc = c, v = u, nrec = 0, nb = 0;
            double gx = gu;
            for (;;) { /* one pass for a straight direction, one per step of a diagonal */
                if (dr != 0 && dc != 0) {
                    yr += dr;
                    xc += dc;
                    gx += SQRT2;
                    v = (yr << sh) | xc;
                    PREFETCH(&state[v]); /* read after the scans if they find jump points */
                    /* Without corner cutting a diagonal step forces nothing: only the goal
                     * stops it here, and three cells decide whether the walk goes on. */
                    if (cut) nb = neighbourhood(bits, W0, yr, xc);
                    if (v == t || (cut && table[k * 512 + nb] >> 8)) {
                        b0[ns] = v; /* the goal, or a jump point with forced neighbours */
                        b1[ns] = u;
                        g0[ns] = gx;
                        ns++;
                        break;
                    }
                }
                const int64_t found = ns;
                if (dc != 0) {
                    const int64_t x =
                        scan(bits, dc > 0 ? fwd : bwd, (yr + 1) * W0, xc, dc, gr == yr ? gc : -1);
                    if (x >= 0) {
                        const int64_t w = (yr << sh) | x;
                        PREFETCH(&state[w]); /* read when the successors are relaxed */
                        b0[ns] = w;
                        b1[ns] = v;
                        g0[ns] = gx + (double)llabs(x - xc);
                        ns++;
                    }
                }
                if (dr != 0) {
                    const int64_t x =
                        scan(bits, dr > 0 ? fwd : bwd, base1 + (xc + 1) * W1, yr, dr,
                             gc == xc ? gr : -1);
                    if (x >= 0) {
                        const int64_t w = (x << sh) | xc;
                        PREFETCH(&state[w]);
                        b0[ns] = w;
                        b1[ns] = v;
                        g0[ns] = gx + (double)llabs(x - yr);
                        ns++;
                    }
                }
                if (v == u) break;
                if (ns > found) { /* a diagonal jump point: check it once the walk is over */
                    b2[nrec] = v;
                    b3[nrec] = found;
                    g1[nrec] = gx;
                    nrec++;
                }
                if (!cut) {
                    if (blocked_at(bits, W0, yr + dr, xc + dc) | blocked_at(bits, W0, yr + dr, xc) |
                        blocked_at(bits, W0, yr, xc + dc))
                        break; /* the next step is illegal */
                } else if (!((table[k * 512 + nb] >> k) & 1)) {
                    break;
                }
            }
            /* The walk's jump points in order; the first one reached as cheaply before ends it
             * (its successors, and those of the cells past it, exist already). Checking after
             * the walk gives the prefetches of their state time to arrive. */
            for (int64_t q = 0; q < nrec; q++) {
                const int64_t w = b2[q];
                const double gw = g1[q];
                if ((state[w].meta >> 32) == stamp && state[w].g <= gw + 1e-9) {
                    ns = b3[q];
                    break;
                }
                state[w].meta = st | (u << 1);
                state[w].g = gw;
                out.inter++;
            }
        }
        for (int64_t j = 0; j < ns; j++) {
            const int64_t v = b0[j];
            const double ng = g0[j];
            const int64_t mv = state[v].meta;
            if ((mv >> 32) == stamp) {
                const double gv = state[v].g;
                /* A closed node is reopened only for a real improvement (never with a
                 * consistent heuristic and exact keys, but keys are quantised). */
                if (ng >= gv || ((mv & 1) && ng >= gv - 1e-9)) continue;
            }
            state[v].g = ng;
            if (v == t && goal_q >= 0) {
                state[v].meta = st | (b1[j] << 1) | 1;
                g_goal = ng;
                continue;
            }
            state[v].meta = st | (b1[j] << 1);
            ar = llabs(gr - (v >> sh));
            ac = llabs(gc - (v & cmask));
            const double fv = ng + (double)(ar > ac ? ar : ac) + OCT * (double)(ar < ac ? ar : ac);
            const int64_t vq = (int64_t)(fv * scale);
            const int64_t vkey = (vq << cellbits) | v;
            if (n + top + ARITY >= cap) {
                out.count = -1;
                return out;
            }
            if (vq <= fq) {
                /* f as low as the node being expanded, the minimum: this successor would be
                 * popped next anyway, so it skips the heap (last in, first out) */
                top++;
                heap[HEAP0 + cap - top] = vkey;
                continue;
            }
            const int64_t i = HEAP0 + n;
            if (i % ARITY == 0) /* the first of a new group of siblings: the rest read as +inf */
                for (int64_t z = 1; z < ARITY; z++) heap[i + z] = INT64_MAX;
            heap_rise(heap, i, vkey);
            n++;
        }
    }
    if (goal_q < 0) return out;
    /* One walk up the parents (each step a likely cache miss), into the heap's memory. */
    int64_t length = 0, cells = 1, v = t;
    for (;;) {
        if (length == heap_len) {
            out.count = -1;
            return out;
        }
        heap[length++] = v;
        if (v == s) break;
        const int64_t p = (state[v].meta >> 1) & 0x7FFFFFFF;
        const int64_t dr = llabs((v >> sh) - (p >> sh)), dc = llabs((v & cmask) - (p & cmask));
        cells += dr > dc ? dr : dc;
        v = p;
    }
    out.count = length;
    out.cells = cells;
    return out;
}

/* ------------------------------------------------------------------------------- Python */

static int grow(void **ptr, int64_t *len, int64_t need, size_t item, int zeroed) {
    if (*len >= need) return 0;
    free(*ptr);
    *ptr = zeroed ? calloc((size_t)need, item) : malloc((size_t)need * item);
    if (*ptr == NULL) {
        *len = 0;
        PyErr_NoMemory();
        return -1;
    }
    *len = need;
    return 1;
}

static void next_stamp(Workspace *ws) {
    ws->stamp++;
    if (ws->stamp < 1 || ws->stamp >= ((int64_t)1 << 31) - 1) {
        memset(ws->state, 0, (size_t)ws->state_len * sizeof(Node));
        ws->stamp = 1;
    }
}

static int read_table(PyObject *obj, int64_t *dst, const char *name) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS) < 0) return -1;
    if (view.len != (Py_ssize_t)(TABLE_SIZE * sizeof(int64_t))) {
        PyErr_Format(PyExc_ValueError, "%s must hold 9 x 512 int64 entries, got %zd bytes", name,
                     view.len);
        PyBuffer_Release(&view);
        return -1;
    }
    memcpy(dst, view.buf, (size_t)view.len);
    PyBuffer_Release(&view);
    return 0;
}

static int Workspace_init(Workspace *self, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"table_nocut", "table_cut", NULL};
    PyObject *nocut, *cut;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OO", kwlist, &nocut, &cut)) return -1;
    if (read_table(nocut, self->table[0], "table_nocut") < 0) return -1;
    if (read_table(cut, self->table[1], "table_cut") < 0) return -1;
    return 0;
}

static void Workspace_dealloc(Workspace *self) {
    free(self->state);
    free(self->heap_mem);
    free(self->bits);
    free(self->buf);
    free(self->gbuf);
    for (int64_t i = 0; i < self->ints_len; i++) Py_XDECREF(self->ints[i]);
    free(self->ints);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* Puts the tuple (row, col) at list[k]; -1 on failure or when the list is full. */
static int put_cell(Workspace *ws, PyObject *list, int64_t k, int64_t r, int64_t c) {
    if (k >= PyList_GET_SIZE(list)) {
        PyErr_SetString(PyExc_RuntimeError, "the path has more cells than counted");
        return -1;
    }
    PyObject *cell = PyTuple_New(2);
    if (cell == NULL) return -1;
    Py_INCREF(ws->ints[r]);
    PyTuple_SET_ITEM(cell, 0, ws->ints[r]);
    Py_INCREF(ws->ints[c]);
    PyTuple_SET_ITEM(cell, 1, ws->ints[c]);
    PyList_SET_ITEM(list, (Py_ssize_t)k, cell);
    return 0;
}

/* The cells of the path through the jump points chain[0 .. count) (goal first) as a list of
 * (row, col) tuples from the start; consecutive jump points share a row, column or diagonal. */
static PyObject *build_path(Workspace *ws, const int64_t *chain, int64_t count, int64_t cells,
                            int64_t shift, int64_t most) {
    if (ws->ints_len < most) {
        PyObject **ints = realloc(ws->ints, (size_t)most * sizeof(PyObject *));
        if (ints == NULL) return PyErr_NoMemory();
        ws->ints = ints;
        for (int64_t i = ws->ints_len; i < most; i++) {
            ints[i] = PyLong_FromLongLong(i);
            if (ints[i] == NULL) {
                ws->ints_len = i;
                return NULL;
            }
        }
        ws->ints_len = most;
    }
    PyObject *list = PyList_New((Py_ssize_t)cells);
    if (list == NULL) return NULL;
    /* Tens of thousands of new tuples: none can be part of a cycle, so the cyclic collector
     * (which would run every 700 of them) pauses while they are made. */
    const int gc_was_on = PyGC_Disable();
    const int64_t cmask = ((int64_t)1 << shift) - 1;
    int64_t r = chain[count - 1] >> shift, c = chain[count - 1] & cmask, k = 0;
    int failed = put_cell(ws, list, k++, r, c);
    for (int64_t j = count - 2; j >= 0 && !failed; j--) {
        const int64_t wr = chain[j] >> shift, wc = chain[j] & cmask;
        const int64_t dr = (wr > r) - (wr < r), dc = (wc > c) - (wc < c);
        while ((r != wr || c != wc) && !failed) {
            r += dr;
            c += dc;
            failed = put_cell(ws, list, k++, r, c);
        }
    }
    if (gc_was_on) PyGC_Enable();
    if (!failed && k != cells) {
        PyErr_SetString(PyExc_RuntimeError, "the path has fewer cells than counted");
        failed = 1;
    }
    if (failed) {
        Py_DECREF(list);
        return NULL;
    }
    return list;
}

static PyObject *Workspace_search(Workspace *self, PyObject *args) {
    PyObject *grid;
    long long sr, sc, gr, gc;
    int cut;
    if (!PyArg_ParseTuple(args, "OLLLLp", &grid, &sr, &sc, &gr, &gc, &cut)) return NULL;
    Py_buffer view;
    if (PyObject_GetBuffer(grid, &view, PyBUF_C_CONTIGUOUS | PyBUF_ND) < 0) return NULL;
    PyObject *result = NULL;
    if (view.ndim != 2 || view.itemsize != 1) {
        PyErr_SetString(PyExc_ValueError, "grid must be a C-contiguous 2-D array of bytes");
        goto done;
    }
    const int64_t rows = view.shape[0], cols = view.shape[1];
    if (rows < 1 || cols < 1 || sr < 0 || sr >= rows || sc < 0 || sc >= cols || gr < 0 ||
        gr >= rows || gc < 0 || gc >= cols) {
        PyErr_SetString(PyExc_ValueError, "start and goal must lie on a non-empty grid");
        goto done;
    }
    /* Heap keys hold a node index and a fixed-point f (< 1.5 cells per cell of the grid) in 62
     * bits; keep at least 8 bits for the fraction (grid_path checks this first). */
    int64_t cb = 1, ib = 1;
    const int fits = rows <= ((int64_t)1 << 24) && cols <= ((int64_t)1 << 24);
    const Layout lay = layout_of(fits ? rows : 1, fits ? cols : 1);
    const int64_t nodes = fits ? rows << lay.shift : 0;
    while (fits && cb < 62 && ((int64_t)1 << cb) < nodes) cb++;
    while (fits && ib < 62 && (double)((int64_t)1 << ib) < 1.5 * (double)(rows * cols + rows + cols) + 2.0)
        ib++;
    if (!fits || cb + ib > 54) {
        PyErr_Format(PyExc_ValueError, "a %lldx%lld grid is too large to search", (long long)rows,
                     (long long)cols);
        goto done;
    }
    int fresh = grow((void **)&self->state, &self->state_len, nodes, sizeof(Node), 1);
    if (fresh < 0) goto done;
    if (fresh) self->stamp = 0;
    if (grow((void **)&self->bits, &self->bits_len, 3 * lay.total, 8, 0) < 0) goto done;
    const int64_t nbuf = 4 * (rows + cols) + 16;
    if (self->buf_len < nbuf) {
        free(self->buf);
        free(self->gbuf);
        self->buf = malloc((size_t)nbuf * 4 * sizeof(int64_t));
        self->gbuf = malloc((size_t)nbuf * 2 * sizeof(double));
        if (self->buf == NULL || self->gbuf == NULL) {
            self->buf_len = 0;
            PyErr_NoMemory();
            goto done;
        }
        self->buf_len = nbuf;
    }
    /* Room for one open-list entry per 8 cells to begin with (untouched room costs nothing);
     * a search that runs out of it runs again with twice as much. */
    const int64_t want = rows * cols / 8 + 256;
    if (grow((void **)&self->heap_mem, &self->heap_len, want, sizeof(int64_t), 0) < 0) goto done;
    const int64_t *table = self->table[cut ? 1 : 0];
    Outcome out;
    int failed = 0;
    Py_BEGIN_ALLOW_THREADS
    pack((const uint8_t *)view.buf, &lay, self->bits);
    jump_masks(self->bits, &lay, cut, self->bits + lay.total, self->bits + 2 * lay.total);
    for (;;) {
        next_stamp(self);
        const int64_t skip = (int64_t)(((uintptr_t)0 - (uintptr_t)self->heap_mem) / 8 % ARITY);
        out = search(self->bits, &lay, sr, sc, gr, gc, table, cut, self->state, self->stamp,
                     self->heap_mem + skip, self->heap_len - skip, self->buf, self->gbuf,
                     self->buf_len);
        if (out.count >= 0) break;
        const int64_t more = 2 * self->heap_len;
        free(self->heap_mem);
        self->heap_mem = malloc((size_t)more * sizeof(int64_t));
        if (self->heap_mem == NULL) {
            self->heap_len = 0;
            failed = 1;
            break;
        }
        self->heap_len = more;
    }
    Py_END_ALLOW_THREADS
    if (failed) {
        PyErr_NoMemory();
        goto done;
    }
    PyObject *path;
    if (out.count == 0) {
        path = Py_NewRef(Py_None);
    } else {
        const int64_t skip = (int64_t)(((uintptr_t)0 - (uintptr_t)self->heap_mem) / 8 % ARITY);
        path = build_path(self, self->heap_mem + skip, out.count, out.cells, lay.shift,
                          rows > cols ? rows : cols);
        if (path == NULL) goto done;
    }
    result = Py_BuildValue("NLL", path, (long long)out.popped, (long long)out.inter);
done:
    PyBuffer_Release(&view);
    return result;
}

static PyMethodDef Workspace_methods[] = {
    {"search", (PyCFunction)Workspace_search, METH_VARARGS,
     "search(grid, start_row, start_col, goal_row, goal_col, corner_cutting)\n--\n\n"
     "Jump point search on a C-contiguous 2-D array of bytes (non-zero = blocked). Returns\n"
     "(path, heap_expanded, diagonal_expanded): the path as a list of (row, col) tuples from\n"
     "start to goal, or None when the goal is unreachable."},
    {NULL, NULL, 0, NULL},
};

static PyMemberDef Workspace_members[] = {
    {"stamp", T_LONGLONG, offsetof(Workspace, stamp), 0,
     "The stamp of the latest search (1 .. 2**31 - 2); the state is cleared when it wraps."},
    {"heap_len", T_LONGLONG, offsetof(Workspace, heap_len), READONLY,
     "Entries the open list has room for."},
    {NULL, 0, 0, 0, NULL},
};

static PyTypeObject WorkspaceType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "dronenav.planning._kernels._jps.Workspace",
    .tp_doc = PyDoc_STR("Search memory kept between calls; use one per thread.\n\n"
                        "Workspace(table_nocut, table_cut): the successor tables of both "
                        "corner rules (9 x 512 int64 each, see jps.successor_table)."),
    .tp_basicsize = sizeof(Workspace),
    .tp_itemsize = 0,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Workspace_init,
    .tp_dealloc = (destructor)Workspace_dealloc,
    .tp_methods = Workspace_methods,
    .tp_members = Workspace_members,
};

static PyObject *py_pack(PyObject *module, PyObject *args) {
    PyObject *grid;
    if (!PyArg_ParseTuple(args, "O", &grid)) return NULL;
    Py_buffer view;
    if (PyObject_GetBuffer(grid, &view, PyBUF_C_CONTIGUOUS | PyBUF_ND) < 0) return NULL;
    PyObject *result = NULL;
    if (view.ndim != 2 || view.itemsize != 1 || view.shape[0] < 1 || view.shape[1] < 1) {
        PyErr_SetString(PyExc_ValueError, "grid must be a non-empty C-contiguous 2-D array of bytes");
    } else {
        const Layout lay = layout_of(view.shape[0], view.shape[1]);
        result = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)lay.total * 8);
        if (result != NULL)
            pack((const uint8_t *)view.buf, &lay, (uint64_t *)PyBytes_AS_STRING(result));
    }
    PyBuffer_Release(&view);
    return result;
}

static PyMethodDef module_methods[] = {
    {"pack", py_pack, METH_VARARGS,
     "pack(grid)\n--\n\nThe packed rows and columns of a grid, as bytes (see jps.py)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT,
    .m_name = "dronenav.planning._kernels._jps",
    .m_doc = "Jump point search over bit-packed rows and columns (the compiled core of grid_path).",
    .m_size = -1,
    .m_methods = module_methods,
};

PyMODINIT_FUNC PyInit__jps(void) {
    if (PyType_Ready(&WorkspaceType) < 0) return NULL;
    PyObject *module = PyModule_Create(&module_def);
    if (module == NULL) return NULL;
    Py_INCREF(&WorkspaceType);
    if (PyModule_AddObject(module, "Workspace", (PyObject *)&WorkspaceType) < 0) {
        Py_DECREF(&WorkspaceType);
        Py_DECREF(module);
        return NULL;
    }
    if (PyModule_AddIntConstant(module, "PAD", PAD) < 0 ||
        PyModule_AddIntConstant(module, "ARITY", ARITY) < 0) {
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
