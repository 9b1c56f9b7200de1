/*
 * Grid passes of the planning layer in C: obstacle inflation by a distance cut off at a radius
 * (inflate.py beside this file is the reference, with the algorithm) and the line-of-sight
 * string pulling of path shortcuts (shortcut.py). Integer arithmetic throughout: the results
 * are those of the references, bit for bit.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#if defined(_MSC_VER)
#define restrict __restrict
#endif

#if defined(__linux__)
#include <sys/mman.h>
#endif

/* A large scratch array, on huge pages where the system offers them (as numpy does): a fresh
 * 4 KiB page costs a fault when first touched, a 2 MiB one the same for 512 times the memory. */
static void *scratch(size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const size_t huge = (size_t)1 << 21;
    if (bytes >= 4 * huge) {
        void *p = NULL;
        if (posix_memalign(&p, huge, bytes) != 0) return NULL;
        madvise(p, bytes, MADV_HUGEPAGE);
        return p;
    }
#endif
    return malloc(bytes);
}

static int read_mask(PyObject *obj, Py_buffer *view, const char *name) {
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_ND) < 0) return -1;
    if (view->ndim != 2 || view->itemsize != 1) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous 2-D array of bytes", name);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------------ inflation */

static void inflate(const uint8_t *blocked, int64_t height, int64_t width, int64_t radius,
                    int disc, int32_t *g, int64_t *half, int32_t *marks, uint8_t *out) {
    const int32_t far = (int32_t)(radius + 1);
    /* down and up each column: the distance to the nearest obstacle in it, capped at far */
    /* (branch-free loops, which the compiler turns into vector instructions) */
    for (int64_t j = 0; j < width; j++) g[j] = blocked[j] ? 0 : far;
    for (int64_t i = 1; i < height; i++) {
        const uint8_t *restrict b = blocked + i * width;
        const int32_t *restrict up = g + (i - 1) * width;
        int32_t *restrict row = g + i * width;
        for (int64_t j = 0; j < width; j++) {
            int32_t d = up[j] + 1;
            d = d < far ? d : far;
            row[j] = b[j] ? 0 : d;
        }
    }
    for (int64_t i = height - 2; i >= 0; i--) {
        const int32_t *restrict dn = g + (i + 1) * width;
        int32_t *restrict row = g + i * width;
        for (int64_t j = 0; j < width; j++) {
            const int32_t d = dn[j] + 1;
            row[j] = d < row[j] ? d : row[j];
        }
    }
    /* half[d]: the half-width of the shape's chord at vertical offset d */
    for (int64_t d = 0; d < far; d++) {
        if (!disc) {
            half[d] = radius;
            continue;
        }
        const int64_t rest = radius * radius - d * d;
        int64_t h = (int64_t)sqrt((double)rest);
        while (h * h > rest) h--;
        while ((h + 1) * (h + 1) <= rest) h++;
        half[d] = h;
    }
    /* along each row, each column within reach inflates an interval: a difference array */
    for (int64_t i = 0; i < height; i++) {
        const int32_t *row = g + i * width;
        memset(marks, 0, (size_t)(width + 1) * sizeof(int32_t));
        for (int64_t q = 0; q < width; q++) {
            const int32_t d = row[q];
            if (d <= radius) {
                const int64_t w = half[d];
                const int64_t lo = q - w > 0 ? q - w : 0;
                const int64_t hi = q + w + 1 < width ? q + w + 1 : width;
                marks[lo] += 1;
                marks[hi] -= 1;
            }
        }
        int32_t running = 0;
        uint8_t *restrict o = out + i * width;
        for (int64_t j = 0; j < width; j++) {
            running += marks[j];
            o[j] = (uint8_t)(running > 0);
        }
    }
}

static PyObject *py_inflate_cutoff(PyObject *module, PyObject *args) {
    (void)module;
    PyObject *obj;
    long long radius;
    int disc;
    if (!PyArg_ParseTuple(args, "OLp", &obj, &radius, &disc)) return NULL;
    if (radius < 0 || radius > 1000000) {
        PyErr_Format(PyExc_ValueError, "radius must be in 0 .. 1000000 cells, got %lld", radius);
        return NULL;
    }
    Py_buffer view;
    if (read_mask(obj, &view, "blocked") < 0) return NULL;
    const int64_t height = view.shape[0], width = view.shape[1];
    PyObject *result = PyByteArray_FromStringAndSize(NULL, (Py_ssize_t)(height * width));
    int32_t *g = scratch((size_t)(height * width > 0 ? height * width : 1) * sizeof(int32_t));
    int64_t *half = malloc((size_t)(radius + 1) * sizeof(int64_t));
    int32_t *marks = malloc((size_t)(width + 1) * sizeof(int32_t));
    if (result == NULL || g == NULL || half == NULL || marks == NULL) {
        Py_XDECREF(result);
        result = NULL;
        if (!PyErr_Occurred()) PyErr_NoMemory();
    } else if (height > 0 && width > 0) {
        uint8_t *out = (uint8_t *)PyByteArray_AS_STRING(result);
        Py_BEGIN_ALLOW_THREADS
        inflate((const uint8_t *)view.buf, height, width, radius, disc, g, half, marks, out);
        Py_END_ALLOW_THREADS
    }
    free(g);
    free(half);
    free(marks);
    PyBuffer_Release(&view);
    return result;
}

/* ------------------------------------------------------------------------ line of sight */

static inline int64_t iabs(int64_t x) { return x < 0 ? -x : x; }

/* Whether the segment between two cell centres touches only cells <= limit (its supercover:
 * both cells beside an exact corner crossing count). */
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

static int inside(const Py_buffer *view, long long i, long long j) {
    return 0 <= i && i < view->shape[0] && 0 <= j && j < view->shape[1];
}

static PyObject *py_line_clear(PyObject *module, PyObject *args) {
    (void)module;
    PyObject *obj;
    long long i0, j0, i1, j1;
    int limit;
    if (!PyArg_ParseTuple(args, "OLLLLi", &obj, &i0, &j0, &i1, &j1, &limit)) return NULL;
    Py_buffer view;
    if (read_mask(obj, &view, "grid") < 0) return NULL;
    PyObject *result = NULL;
    if (!inside(&view, i0, j0) || !inside(&view, i1, j1)) {
        PyErr_SetString(PyExc_ValueError, "both ends must be cells of the grid");
    } else {
        const int clear =
            line_clear((const uint8_t *)view.buf, view.shape[1], i0, j0, i1, j1, limit);
        result = PyBool_FromLong(clear);
    }
    PyBuffer_Release(&view);
    return result;
}

static PyObject *py_shortcut(PyObject *module, PyObject *args) {
    (void)module;
    PyObject *obj, *cells;
    if (!PyArg_ParseTuple(args, "OO", &obj, &cells)) return NULL;
    Py_buffer view, path;
    if (read_mask(obj, &view, "mask") < 0) return NULL;
    if (PyObject_GetBuffer(cells, &path, PyBUF_C_CONTIGUOUS | PyBUF_ND) < 0) {
        PyBuffer_Release(&view);
        return NULL;
    }
    PyObject *result = NULL;
    const int64_t *p = (const int64_t *)path.buf;
    if (path.ndim != 2 || path.itemsize != 8 || path.shape[1] != 2) {
        PyErr_SetString(PyExc_ValueError, "the path must be a C-contiguous (N, 2) int64 array");
        goto done;
    }
    const int64_t n = path.shape[0];
    for (int64_t k = 0; k < n; k++)
        if (!inside(&view, p[2 * k], p[2 * k + 1])) {
            PyErr_SetString(PyExc_ValueError, "the path leaves the mask");
            goto done;
        }
    result = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(n > 0 ? n : 0));
    if (result == NULL || n == 0) goto done;
    uint8_t *keep = (uint8_t *)PyBytes_AS_STRING(result);
    const uint8_t *grid = (const uint8_t *)view.buf;
    const int64_t width = view.shape[1];
    Py_BEGIN_ALLOW_THREADS
    /* greedy string pulling: from each kept vertex, as far along the path as sight allows */
    memset(keep, 0, (size_t)n);
    keep[0] = 1;
    int64_t anchor = 0;
    while (anchor < n - 1) {
        int64_t k = anchor + 1;
        while (k + 1 < n && line_clear(grid, width, p[2 * anchor], p[2 * anchor + 1],
                                       p[2 * (k + 1)], p[2 * (k + 1) + 1], 0))
            k++;
        keep[k] = 1;
        anchor = k;
    }
    Py_END_ALLOW_THREADS
done:
    PyBuffer_Release(&path);
    PyBuffer_Release(&view);
    return result;
}

static PyMethodDef module_methods[] = {
    {"inflate_cutoff", py_inflate_cutoff, METH_VARARGS,
     "inflate_cutoff(blocked, radius, disc)\n--\n\n"
     "inflate.inflate_cutoff; the mask comes back as a bytearray (0 / 1), row by row."},
    {"line_clear", py_line_clear, METH_VARARGS,
     "line_clear(grid, i0, j0, i1, j1, limit)\n--\n\nshortcut.line_clear."},
    {"shortcut", py_shortcut, METH_VARARGS,
     "shortcut(mask, path)\n--\n\n"
     "shortcut.shortcut_keep: which vertices string pulling keeps, as bytes (0 / 1)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT,
    .m_name = "dronenav.planning._kernels._raster",
    .m_doc = "Inflation and line-of-sight shortcuts in C.",
    .m_size = -1,
    .m_methods = module_methods,
};

PyMODINIT_FUNC PyInit__raster(void) { return PyModule_Create(&module_def); }
