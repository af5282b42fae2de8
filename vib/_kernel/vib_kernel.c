/*
 * vib native stepping kernel: executes the master's schedule (vib/graph.py) for a range of
 * communication points, calling the FMUs through the FMI function pointers that fmpy loaded.
 *
 * It is a line-by-line transcription of vib.master._Runner (the reference implementation):
 *   point k:  values[bind_slots] = chunk[k - chunk_k0]
 *             run the schedule (Exchange / Transfer / NodeSum / Loop), then the late exchanges
 *             every value finite, else stop (VK_NONFINITE)
 *             record (if k is a recorded point), then doStep(t_k, h) of every component
 *   t_k = t0 + k*h from the integer k (never t += h).
 * Loops: Newton on the tear variables with a forward-difference Jacobian
 * (dx_j = 1.49e-8 * max(1, |x_j|)), reused across points and refreshed when the residual
 * does not halve, Broyden's rank-one update after every step, convergence when
 * |r_i| <= atol + rtol * max(|x_i|, |x_i + r_i|) for every i.
 *
 * Arithmetic is the same as numpy's, operation by operation: no fused multiply-add where
 * numpy rounds twice (-ffp-contract=off, or ISO C mode, or the pragma below). numpy's
 * `coef @ v`, `jac @ dx` and `np.linalg.solve` go through BLAS/LAPACK (ddot, dgemv, dgesv);
 * vib.kernel passes the same routines from scipy's exported capsules
 * (scipy.linalg.cython_blas / cython_lapack) after checking that they reproduce numpy bit for
 * bit; otherwise the plain loops below are used (documented tolerance).
 *
 * The first FMI status worse than Warning, a non-finite value or a loop failure stops the
 * run; vk_system.err tells Python where, so that it raises the usual VibError.
 * No allocation, no global state: every buffer belongs to the caller (numpy arrays).
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "vk_fmi.h"

#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

/* Not inlined into its caller (a loop solve inlined into run_ops, which it calls back, left
   run_ops' per-op dispatch spilling its pointers to the stack) */
#if defined(__GNUC__)
#define VK_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define VK_NOINLINE __declspec(noinline)
#else
#define VK_NOINLINE
#endif

#if defined(_WIN32)
#define VK_EXPORT __declspec(dllexport)
#else
#define VK_EXPORT __attribute__((visibility("default")))
#endif

#define VK_ABI_VERSION 13

/* SHA-256 of vib_kernel.c and vk_fmi.h, defined by vib/_kernel/build.py */
#ifndef VK_SOURCE_DIGEST
#define VK_SOURCE_DIGEST ""
#endif

/* return codes (vk_error.code) */
enum {
    VK_OK = 0,
    VK_FMU_STATUS = 1,     /* an FMI call returned a status > Warning */
    VK_FMU_TERMINATE = 2,  /* fmi3DoStep asked to terminate the simulation */
    VK_NONFINITE = 3,      /* a slot is NaN or infinite after the schedule */
    VK_LOOP_MAXITER = 4,   /* Newton did not converge in max_iter iterations */
    VK_LOOP_SINGULAR = 5,  /* exactly singular Jacobian */
    VK_LOOP_NONFINITE = 6  /* non-finite Newton step */
};

/* which FMI function failed (vk_error.function) */
enum { VK_FN_SET = 0, VK_FN_GET = 1, VK_FN_STEP = 2 };

/* operation kinds (first word of an op) */
enum { VK_OP_EXCHANGE = 0, VK_OP_TRANSFER = 1, VK_OP_NODESUM = 2, VK_OP_LOOP = 3 };

#define VK_OP_WIDTH 7   /* EXCHANGE: kind comp set_off n_set get_off n_get xop
                           TRANSFER: kind n dst_off src_off ab_off dst src
                           NODESUM:  kind dst src_off n coef_off - -
                           LOOP:     kind loop - - - - -
                           xop: the exchange's index in vk_system.xops (vk_prepare);
                           dst src: a transfer of one value, its slots (idx[dst_off],
                           idx[src_off]), read in place of the offsets */
#define VK_LOOP_WIDTH 7 /* n tear_off body_first body_count update_op vec_off jac_off */
#define VK_NODE_WIDTH 5 /* node_slot dst_off n_targets ab_off column (in rec_node_res) */

#define VK_FLAG_INIT 1  /* the point in initialization mode: no recording, no doStep */

typedef void (*vk_fn)(void);

/* BLAS / LAPACK with the Fortran (LP64) interface, as scipy.linalg.cython_blas and
   cython_lapack export them */
typedef double vk_ddot_t(int *n, double *x, int *incx, double *y, int *incy);
typedef void vk_dgemv_t(char *trans, int *m, int *n, double *alpha, double *a, int *lda,
                        double *x, int *incx, double *beta, double *y, int *incy);
typedef void vk_dgesv_t(int *n, int *nrhs, double *a, int *lda, int *ipiv, double *b, int *ldb,
                        int *info);

/* Where the kernel is, for crash reports of an isolated child: vib.isolation.Tracker. */
typedef struct vk_track {
    int64_t instance;   /* component being called */
    double time;        /* communication point t_k */
} vk_track;

/* An exchange resolved once (vk_prepare): the instance, its functions, the value references
 * and where the values are, so that the call reads one record. When the set (get) slots are
 * consecutive the FMU reads (writes) values[] in place; else set_src (get_dst) is NULL and
 * the values are copied through the scratch buffer. */
typedef struct vk_xop {
    void *inst;
    vk_fn set_fn;
    vk_fn get_fn;
    const uint32_t *set_vr;
    const uint32_t *get_vr;
    const double *set_src;
    double *get_dst;
    const int64_t *set_slots;
    const int64_t *get_slots;
    int64_t n_set;
    int64_t n_get;
    int64_t comp;
    int64_t fmi2;
    int64_t direct;  /* FMI 2, values set and got in place (set_src, and get_dst or no get) */
} vk_xop;

typedef struct vk_error {
    int64_t code;
    int64_t step;       /* communication point k */
    int64_t op;         /* index of the failing op in vk_system.ops */
    int64_t component;  /* component index (FMU errors) */
    int64_t function;   /* VK_FN_* */
    int64_t status;     /* FMI status returned */
    int64_t loop;       /* loop index (loop errors; VK_NONFINITE: the loop whose residual
                           was NaN/inf, -1: the check of every slot after the schedule) */
    int64_t iterations; /* Newton iterations done (loop errors) */
    double fmu_time;    /* VK_FMU_TERMINATE: the time the FMU reached (lastSuccessfulTime) */
} vk_error;

/* Every field is 8 bytes wide (int64_t, double or a pointer): no padding, and the ctypes
 * mirror in vib/kernel.py is checked against vk_sizeof_system(). */
typedef struct vk_system {
    int64_t n_slots;
    double *values;
    /* schedule: ops [0, n_sched) then the late exchanges [n_sched, n_sched + n_late) */
    int64_t n_sched;
    int64_t n_late;
    const int64_t *ops;
    const int64_t *idx;    /* slot indices */
    const uint32_t *vrs;   /* value references, parallel to idx for exchanges */
    const double *coef;    /* transfer gains/offsets, node coefficients */
    /* components */
    int64_t n_comps;
    const int64_t *fmi;    /* 2 or 3 */
    void *const *inst;     /* fmi2Component / fmi3Instance */
    const vk_fn *set_fn;   /* fmi2SetReal / fmi3SetFloat64 */
    const vk_fn *get_fn;   /* fmi2GetReal / fmi3GetFloat64 */
    const vk_fn *step_fn;  /* fmi2DoStep / fmi3DoStep */
    /* loops */
    int64_t n_loops;
    const int64_t *loops;
    double *loop_x;        /* persistent guess per loop (the last solution) */
    double *loop_r;        /* residual at the current iterate */
    double *loop_jac;      /* persistent Jacobian per loop, row-major */
    int64_t *loop_has_jac;
    int64_t *iterations;   /* per loop, at the last solve */
    double *residuals;     /* per loop, max |r| at the last solve */
    double *work;          /* scratch: >= 6*max_n + max_n*max_n + max exchange width */
    int *iwork;            /* scratch: >= max_n (pivots) */
    double rtol;
    double atol;
    int64_t max_iter;
    vk_fn ddot;            /* NULL: plain loops */
    vk_fn dgemv;
    vk_fn dgesv;
    int64_t scalar_fast;   /* 1: numpy's 1x1 solve is -r/J and its 1-term dot is x*y (checked) */
    /* profile bindings */
    int64_t n_bind;
    const int64_t *bind_slots;
    /* exchanges resolved by vk_prepare into a caller buffer of n_xops * vk_sizeof_xop() */
    int64_t n_xops;
    vk_xop *xops;
    /* recording */
    int64_t n_rec;
    const int64_t *rec_k;
    int64_t n_rec_slots;     /* recorded entries written per point */
    const int64_t *rec_slots;
    double *rec_values;      /* columns x n_rec (column-major n_rec x columns), zeroed by the
                                caller: only values whose bits are not all zero are written */
    int64_t *rec_iterations; /* n_rec x n_loops */
    double *rec_residuals;   /* n_rec x n_loops */
    int64_t n_nodes;         /* node rows (the nodes with targets compared per point) */
    const int64_t *nodes;
    double *rec_node_res;    /* nodes x n_rec (column-major n_rec x nodes), zeroed by the
                                caller: only nonzero residuals are written, into the column
                                of each row (VK_NODE_WIDTH); a node without a row keeps 0 */
    int64_t rec_pos;         /* next row to record */
    /* grid */
    double t0;
    double h;
    int64_t n_steps;
    vk_error err;
    vk_track *track;         /* NULL, or shared memory the parent reads after a crash */
    /* NULL: record the slots' values as they are; else record rec_a[i] * value + rec_b[i]
       (the SI conversion of vib.stepping.build_result, the same two roundings) */
    const double *rec_a;
    const double *rec_b;
    /* numpy's x @ y of n <= small_dot terms is the plain sequential sum 0.0 + x0*y0 + ...
       (checked against numpy by vib.kernel; OpenBLAS's ddot adds a tail of < 16 terms so):
       node sums that short are added up here, without a BLAS call */
    int64_t small_dot;
    /* with rec_a: recorded entry i goes to column rec_cols[i], and the first n_rec_plain
       entries have the SI conversion a = 1, b = +0.0 (their rec_a, rec_b are not read):
       1 * v + 0.0 is v, except -0.0 -> +0.0, so they are written as v when v != 0.0 (the
       same bits in the zeroed column). rec_cols NULL (or rec_a NULL): entry i is column i,
       every entry converted by rec_a, rec_b (if any), n_rec_plain not used. A column no
       entry goes to stays +0.0. */
    const int64_t *rec_cols;
    int64_t n_rec_plain;
} vk_system;

VK_EXPORT int64_t vk_abi_version(void) { return VK_ABI_VERSION; }
VK_EXPORT int64_t vk_sizeof_system(void) { return (int64_t)sizeof(vk_system); }
VK_EXPORT const char *vk_source_digest(void) { return VK_SOURCE_DIGEST; }
VK_EXPORT int64_t vk_sizeof_xop(void) { return (int64_t)sizeof(vk_xop); }

static int consecutive(const int64_t *slots, int64_t n) {
    int64_t i;
    for (i = 1; i < n; i++) {
        if (slots[i] != slots[0] + i) return 0;
    }
    return n > 0;
}

static int64_t fail_fmu(vk_system *s, int64_t code, int64_t k, int64_t op, int64_t comp,
                        int64_t function, int64_t status) {
    s->err.code = code;
    s->err.step = k;
    s->err.op = op;
    s->err.component = comp;
    s->err.function = function;
    s->err.status = status;
    return code;
}

static int64_t fail_loop(vk_system *s, int64_t code, int64_t k, int64_t op, int64_t loop,
                         int64_t iterations) {
    s->err.code = code;
    s->err.step = k;
    s->err.op = op;
    s->err.loop = loop;
    s->err.iterations = iterations;
    return code;
}

/* ---------------------------------------------------------------------------------------
 * elementary operations */

/* One exchange (op): set the inputs, get the outputs. A NaN or an infinity got is not looked
   for here: the end of the point checks every value (vk_run). */
static int64_t exchange(vk_system *s, const vk_xop *x, const int64_t *op, int64_t k,
                        double *buf) {
    double *values = s->values;
    int64_t i;
    int status;
    if (x->direct) {
        /* the usual exchange, the same calls as below without their alternatives */
        status = ((vk_fmi2_set_real *)x->set_fn)(x->inst, x->set_vr, (size_t)x->n_set, x->set_src);
        if (status > 1) {
            return fail_fmu(s, VK_FMU_STATUS, k, (op - s->ops) / VK_OP_WIDTH, x->comp, VK_FN_SET,
                            status);
        }
        if (x->n_get > 0) {
            status = ((vk_fmi2_get_real *)x->get_fn)(x->inst, x->get_vr, (size_t)x->n_get,
                                                     x->get_dst);
            if (status > 1) {
                return fail_fmu(s, VK_FMU_STATUS, k, (op - s->ops) / VK_OP_WIDTH, x->comp,
                                VK_FN_GET, status);
            }
        }
        return VK_OK;
    }
    if (x->n_set > 0) {
        const double *in = x->set_src;
        if (in == NULL) {
            for (i = 0; i < x->n_set; i++) buf[i] = values[x->set_slots[i]];
            in = buf;
        }
        if (x->fmi2) {
            status = ((vk_fmi2_set_real *)x->set_fn)(x->inst, x->set_vr, (size_t)x->n_set, in);
        } else {
            status = ((vk_fmi3_set_float64 *)x->set_fn)(x->inst, x->set_vr, (size_t)x->n_set, in,
                                                        (size_t)x->n_set);
        }
        if (status > 1) {
            return fail_fmu(s, VK_FMU_STATUS, k, (op - s->ops) / VK_OP_WIDTH, x->comp, VK_FN_SET,
                            status);
        }
    }
    if (x->n_get > 0) {
        double *out = x->get_dst != NULL ? x->get_dst : buf;
        if (x->fmi2) {
            status = ((vk_fmi2_get_real *)x->get_fn)(x->inst, x->get_vr, (size_t)x->n_get, out);
        } else {
            status = ((vk_fmi3_get_float64 *)x->get_fn)(x->inst, x->get_vr, (size_t)x->n_get, out,
                                                        (size_t)x->n_get);
        }
        if (status > 1) {
            return fail_fmu(s, VK_FMU_STATUS, k, (op - s->ops) / VK_OP_WIDTH, x->comp, VK_FN_GET,
                            status);
        }
        if (x->get_dst == NULL) {
            for (i = 0; i < x->n_get; i++) values[x->get_slots[i]] = buf[i];
        }
    }
    return VK_OK;
}

/* Resolve every exchange op into s->xops (once per run, after the arrays are in place). */
VK_EXPORT void vk_prepare(vk_system *s) {
    int64_t j, n = 0;
    const int64_t total = s->n_sched + s->n_late;
    int64_t count = total;
    for (j = 0; j < s->n_loops; j++) {
        const int64_t *d = s->loops + j * VK_LOOP_WIDTH;
        if (d[2] + d[3] > count) count = d[2] + d[3];
        if (d[4] + 1 > count) count = d[4] + 1;
    }
    for (j = 0; j < count && n < s->n_xops; j++) {
        const int64_t *op = s->ops + j * VK_OP_WIDTH;
        vk_xop *x;
        if (op[0] != VK_OP_EXCHANGE) continue;
        x = s->xops + op[6];
        x->comp = op[1];
        x->fmi2 = s->fmi[op[1]] == 2;
        x->inst = s->inst[op[1]];
        x->set_fn = s->set_fn[op[1]];
        x->get_fn = s->get_fn[op[1]];
        x->n_set = op[3];
        x->n_get = op[5];
        x->set_vr = s->vrs + op[2];
        x->get_vr = s->vrs + op[4];
        x->set_slots = s->idx + op[2];
        x->get_slots = s->idx + op[4];
        x->set_src = consecutive(x->set_slots, x->n_set) ? s->values + x->set_slots[0] : NULL;
        x->get_dst = consecutive(x->get_slots, x->n_get) ? s->values + x->get_slots[0] : NULL;
        x->direct = x->fmi2 && x->set_src != NULL && (x->n_get == 0 || x->get_dst != NULL);
        n++;
    }
}

/* values[dst] = a * values[src] + b, all right-hand sides first (numpy semantics) */
static void transfer(double *values, const int64_t *idx, const double *coef, const int64_t *op,
                     double *buf) {
    const int64_t n = op[1];
    const int64_t *dst = idx + op[2], *src = idx + op[3];
    const double *a = coef + op[4], *b = a + n;
    int64_t i;
    if (n == 1) {
        values[dst[0]] = a[0] * values[src[0]] + b[0];
        return;
    }
    for (i = 0; i < n; i++) buf[i] = a[i] * values[src[i]] + b[i];
    for (i = 0; i < n; i++) values[dst[i]] = buf[i];
}

/* float(x @ y) as numpy computes it: 0.0 + cblas_ddot(n, x, 1, y, 1) */
static double dot(const vk_system *s, int64_t n, const double *x, const double *y) {
    double sum = 0.0;
    int64_t i;
    if (n <= 0) return 0.0;
    if (n == 1 && s->scalar_fast) return sum + x[0] * y[0];
    if (s->ddot != NULL && n > s->small_dot) {
        int nn = (int)n, one = 1;
        return sum + ((vk_ddot_t *)s->ddot)(&nn, (double *)x, &one, (double *)y, &one);
    }
    for (i = 0; i < n; i++) sum += x[i] * y[i];
    return sum;
}

/* inline_max: the longest sum added up here (s->small_dot, or every length without ddot) */
static void node_sum(const vk_system *s, double *values, const int64_t *idx,
                     const double *coefs, int64_t inline_max, const int64_t *op, double *buf) {
    const int64_t n = op[3];
    const int64_t *src = idx + op[2];
    const double *coef = coefs + op[4];
    int64_t i;
    double v;
    if (n <= inline_max) {
        /* dot()'s plain sum, reading the terms in place (no copy, no BLAS call) */
        v = 0.0;
        for (i = 0; i < n; i++) v += coef[i] * values[src[i]];
        values[op[1]] = v;
        return;
    }
    for (i = 0; i < n; i++) buf[i] = values[src[i]];
    values[op[1]] = dot(s, n, coef, buf);
}

static VK_NOINLINE int64_t solve_loop(vk_system *s, int64_t li, int64_t opi, int64_t k);

/* Run ops [first, first + count). The pointers the loop needs are read once: the FMI calls
   it makes could, as far as the compiler knows, change *s. */
static int64_t run_ops(vk_system *s, int64_t first, int64_t count, int64_t k, double *buf) {
    const int64_t *op = s->ops + first * VK_OP_WIDTH;
    const int64_t *const end = op + count * VK_OP_WIDTH;
    const vk_xop *const xops = s->xops;
    vk_track *const track = s->track;
    double *const values = s->values;
    const int64_t *const idx = s->idx;
    const double *const coef = s->coef;
    const int64_t inline_max = s->ddot == NULL ? INT64_MAX : s->small_dot;
    for (; op < end; op += VK_OP_WIDTH) {
        int64_t rc;
        switch (op[0]) {
            case VK_OP_EXCHANGE: {
                const vk_xop *x = xops + op[6];
                if (track) track->instance = x->comp;
                rc = exchange(s, x, op, k, buf);
                if (rc != VK_OK) return rc;
                break;
            }
            case VK_OP_TRANSFER:
                if (op[1] == 1) {
                    /* one value (most transfers): its slots in the op, transfer()'s operation */
                    const double *ab = coef + op[4];
                    values[op[5]] = ab[0] * values[op[6]] + ab[1];
                } else {
                    transfer(values, idx, coef, op, buf);
                }
                break;
            case VK_OP_NODESUM:
                node_sum(s, values, idx, coef, inline_max, op, buf);
                break;
            default:
                rc = solve_loop(s, op[1], (op - s->ops) / VK_OP_WIDTH, k);
                if (rc != VK_OK) return rc;
                break;
        }
    }
    return VK_OK;
}

/* ---------------------------------------------------------------------------------------
 * algebraic loops (vib.master._Runner.solve_loop, same order of operations) */

typedef struct {
    int64_t n;
    int64_t li;            /* loop index */
    const int64_t *tear;
    int64_t body_first, body_count;
    const int64_t *update; /* a TRANSFER op */
    double *xs, *r, *jac;
    /* scratch */
    double *x, *rn, *dx, *tmp, *xp, *a, *buf;
} vk_loop;

/* r = (a * values[src] + b) - x after running the body with values[tear] = x */
static int64_t residual(vk_system *s, const vk_loop *L, const double *x, double *r, int64_t k) {
    const int64_t *up = L->update;
    const int64_t *src = s->idx + up[3];
    const double *a = s->coef + up[4], *b = a + up[1];
    int64_t i, rc;
    for (i = 0; i < L->n; i++) s->values[L->tear[i]] = x[i];
    rc = run_ops(s, L->body_first, L->body_count, k, L->buf);
    if (rc != VK_OK) return rc;
    for (i = 0; i < L->n; i++) {
        double updated = a[i] * s->values[src[i]] + b[i];
        r[i] = updated - x[i];
    }
    /* a NaN/inf from an FMU inside the loop is reported as such (naming the slot), not as
       a loop that failed to converge; the Python path does the same */
    for (i = 0; i < L->n; i++) {
        if (!isfinite(r[i])) {
            s->err.code = VK_NONFINITE;
            s->err.step = k;
            s->err.loop = L->li; /* the residual's check (vib.graph.Loop.residual_values) */
            return VK_NONFINITE;
        }
    }
    return VK_OK;
}

/* np.max(np.abs(r)): NaN propagates */
static double max_abs(const double *r, int64_t n) {
    double m = fabs(r[0]);
    int64_t i;
    if (isnan(m)) return m;
    for (i = 1; i < n; i++) {
        double v = fabs(r[i]);
        if (isnan(v)) return v;
        if (v > m) m = v;
    }
    return m;
}

static int converged(const vk_system *s, const double *r, const double *x, int64_t n) {
    int64_t i;
    for (i = 0; i < n; i++) {
        double ax = fabs(x[i]), axr = fabs(x[i] + r[i]), m, limit;
        m = (isnan(ax) || isnan(axr)) ? (double)NAN : (ax >= axr ? ax : axr);
        limit = s->atol + s->rtol * m;
        if (!(fabs(r[i]) <= limit)) return 0;
    }
    return 1;
}

/* forward differences, column by column: jac[:, j] = (r(x + dx_j e_j) - r) / dx_j */
static int64_t jacobian(vk_system *s, const vk_loop *L, const double *x, const double *r, int64_t k) {
    const int64_t n = L->n;
    int64_t i, j, rc;
    for (j = 0; j < n; j++) {
        double ax = fabs(x[j]);
        double step = 1.49e-8 * (ax > 1.0 ? ax : 1.0);
        for (i = 0; i < n; i++) L->xp[i] = x[i];
        L->xp[j] += step;
        rc = residual(s, L, L->xp, L->tmp, k);
        if (rc != VK_OK) return rc;
        for (i = 0; i < n; i++) L->jac[i * n + j] = (L->tmp[i] - r[i]) / step;
    }
    return VK_OK;
}

/* dx = solve(jac, -r); 1 when exactly singular */
static int newton_step(vk_system *s, const vk_loop *L, const double *r, double *dx) {
    const int64_t n = L->n;
    double *a = L->a;
    int64_t i, j, c;
    if (n == 1 && s->scalar_fast) {
        /* LAPACK's 1x1 dgesv: singular iff the pivot is exactly zero, else b / a */
        if (L->jac[0] == 0.0) return 1;
        dx[0] = -r[0] / L->jac[0];
        return 0;
    }
    if (s->dgesv != NULL) {
        /* what np.linalg.solve does: a column-major copy, then LAPACK dgesv */
        int nn = (int)n, nrhs = 1, lda = (int)n, ldb = (int)n, info = 0;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) a[i + j * n] = L->jac[i * n + j];
        for (i = 0; i < n; i++) dx[i] = -r[i];
        ((vk_dgesv_t *)s->dgesv)(&nn, &nrhs, a, &lda, s->iwork, dx, &ldb, &info);
        return info != 0;
    }
    /* Gaussian elimination with partial pivoting, row-major copy */
    memcpy(a, L->jac, (size_t)(n * n) * sizeof(double));
    for (i = 0; i < n; i++) dx[i] = -r[i];
    for (c = 0; c < n; c++) {
        int64_t p = c;
        double best = fabs(a[c * n + c]);
        for (i = c + 1; i < n; i++) {
            if (fabs(a[i * n + c]) > best) {
                best = fabs(a[i * n + c]);
                p = i;
            }
        }
        if (a[p * n + c] == 0.0) return 1;
        if (p != c) {
            double t;
            for (j = 0; j < n; j++) {
                t = a[c * n + j];
                a[c * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
            t = dx[c];
            dx[c] = dx[p];
            dx[p] = t;
        }
        for (i = c + 1; i < n; i++) {
            double f = a[i * n + c] / a[c * n + c];
            for (j = c + 1; j < n; j++) a[i * n + j] -= f * a[c * n + j];
            dx[i] -= f * dx[c];
        }
    }
    for (i = n - 1; i >= 0; i--) {
        double v = dx[i];
        for (j = i + 1; j < n; j++) v -= a[i * n + j] * dx[j];
        dx[i] = v / a[i * n + i];
    }
    return 0;
}

/* out = jac @ v as numpy computes it (n == 1: a dot product; else cblas_dgemv) */
static void mat_vec(const vk_system *s, int64_t n, const double *jac, const double *v, double *out) {
    int64_t i;
    if (n == 1) {
        out[0] = dot(s, 1, jac, v);
        return;
    }
    if (s->dgemv != NULL) {
        /* numpy's row-major jac @ v is the column-major transposed product */
        char trans = 'T';
        int nn = (int)n, one = 1;
        double alpha = 1.0, beta = 0.0;
        ((vk_dgemv_t *)s->dgemv)(&trans, &nn, &nn, &alpha, (double *)jac, &nn, (double *)v, &one,
                                 &beta, out, &one);
        return;
    }
    for (i = 0; i < n; i++) {
        int64_t j;
        double sum = 0.0;
        for (j = 0; j < n; j++) sum += jac[i * n + j] * v[j];
        out[i] = sum;
    }
}

static VK_NOINLINE int64_t solve_loop(vk_system *s, int64_t li, int64_t opi, int64_t k) {
    const int64_t *d = s->loops + li * VK_LOOP_WIDTH;
    vk_loop L;
    const int64_t n = d[0];
    int64_t iterations = 0, i, j, rc;
    int fresh = 0;
    double prev_norm = (double)INFINITY;
    double *w = s->work;
    L.n = n;
    L.li = li;
    L.tear = s->idx + d[1];
    L.body_first = d[2];
    L.body_count = d[3];
    L.update = s->ops + d[4] * VK_OP_WIDTH;
    L.xs = s->loop_x + d[5];
    L.r = s->loop_r + d[5];
    L.jac = s->loop_jac + d[6];
    L.x = w;
    L.rn = w + n;
    L.dx = w + 2 * n;
    L.tmp = w + 3 * n;
    L.xp = w + 4 * n;
    L.a = w + 5 * n;
    L.buf = w + 5 * n + n * n;

    for (i = 0; i < n; i++) L.x[i] = L.xs[i];
    rc = residual(s, &L, L.x, L.r, k);
    if (rc != VK_OK) return rc;
    while (!converged(s, L.r, L.x, n)) {
        double norm, denom;
        if (iterations >= s->max_iter) return fail_loop(s, VK_LOOP_MAXITER, k, opi, li, iterations);
        norm = max_abs(L.r, n);
        if (!s->loop_has_jac[li] || (iterations > 0 && norm > 0.5 * prev_norm && !fresh)) {
            rc = jacobian(s, &L, L.x, L.r, k);
            if (rc != VK_OK) return rc;
            s->loop_has_jac[li] = 1;
            fresh = 1;
        } else {
            fresh = 0;
        }
        prev_norm = norm;
        if (newton_step(s, &L, L.r, L.dx)) return fail_loop(s, VK_LOOP_SINGULAR, k, opi, li, iterations);
        for (i = 0; i < n; i++) {
            if (!isfinite(L.dx[i])) return fail_loop(s, VK_LOOP_NONFINITE, k, opi, li, iterations);
        }
        for (i = 0; i < n; i++) L.x[i] = L.x[i] + L.dx[i];
        rc = residual(s, &L, L.x, L.rn, k);
        if (rc != VK_OK) return rc;
        /* Broyden: jac += outer(dr - jac @ dx, dx) / (dx @ dx) */
        denom = dot(s, n, L.dx, L.dx);
        if (denom > 0.0) {
            mat_vec(s, n, L.jac, L.dx, L.tmp);
            for (i = 0; i < n; i++) {
                double dr = L.rn[i] - L.r[i];
                L.tmp[i] = dr - L.tmp[i];
            }
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) L.jac[i * n + j] = L.jac[i * n + j] + (L.tmp[i] * L.dx[j]) / denom;
        }
        for (i = 0; i < n; i++) L.r[i] = L.rn[i];
        iterations++;
    }
    for (i = 0; i < n; i++) L.xs[i] = L.x[i];
    s->iterations[li] = iterations;
    s->residuals[li] = n > 0 ? max_abs(L.r, n) : 0.0;
    return VK_OK;
}

/* ---------------------------------------------------------------------------------------
 * communication points */

static void record(vk_system *s) {
    const int64_t row = s->rec_pos;
    const double *v = s->values;
    int64_t i, j;
    /* column by column, into zeroed memory: a +0.0 (all bits zero) is already there, so a
       signal that stays 0 throughout (a probe of an idle load, a fuel term that does not
       apply) leaves its column's pages untouched */
    double *const out = s->rec_values + row;
    const int64_t n_rec = s->n_rec, n_slots = s->n_rec_slots;
    const int64_t *const slots = s->rec_slots;
    const int64_t *const cols = s->rec_cols;
    const double *const a = s->rec_a, *const b = s->rec_b;
    if (a != NULL && cols != NULL) {
        const int64_t n_plain = s->n_rec_plain < n_slots ? s->n_rec_plain : n_slots;
        for (i = 0; i < n_plain; i++) {
            const double x = v[slots[i]];
            if (x != 0.0) out[cols[i] * n_rec] = x;
        }
        for (; i < n_slots; i++) {
            const double x = v[slots[i]] * a[i] + b[i];
            uint64_t bits;
            memcpy(&bits, &x, sizeof bits);
            if (bits != 0u) out[cols[i] * n_rec] = x;
        }
    } else {
        double *col = out;
        for (i = 0; i < n_slots; i++, col += n_rec) {
            const double x = a != NULL ? v[slots[i]] * a[i] + b[i] : v[slots[i]];
            uint64_t bits;
            memcpy(&bits, &x, sizeof bits);
            if (bits != 0u) *col = x;
        }
    }
    for (i = 0; i < s->n_loops; i++) {
        s->rec_iterations[row * s->n_loops + i] = s->iterations[i];
        s->rec_residuals[row * s->n_loops + i] = s->residuals[i];
    }
    {
        const int64_t n_nodes = s->n_nodes;
        const int64_t *nd = s->nodes;
        const int64_t *const idx = s->idx;
        const double *const coef = s->coef;
        double *const node_res = s->rec_node_res + row;
        for (i = 0; i < n_nodes; i++, nd += VK_NODE_WIDTH) {
            const double node = v[nd[0]];
            const int64_t *dst = idx + nd[1];
            const double *ab = coef + nd[3];
            const int64_t n_t = nd[2];
            double res = 0.0;
            for (j = 0; j < n_t; j++) {
                double e = fabs(ab[2 * j] * node + ab[2 * j + 1] - v[dst[j]]);
                if (e > res) res = e;
            }
            /* column by column, into zeroed memory: a zero (+0.0, the only zero res can be) is
               already there, and a node outside the loops has zero residuals only, so its
               column's pages are never touched (the OS never has to provide them) */
            if (res != 0.0) node_res[nd[4] * n_rec] = res;
        }
    }
    s->rec_pos = row + 1;
}

/* every values[i] finite: x - x is +0.0 for a finite x and NaN for an infinity or a NaN, so
   the sum of them is +0.0 exactly when every value is finite (eight partial sums, which the
   compiler keeps in vector registers: a few instructions per value) */
static int all_finite(const double *values, int64_t n) {
    double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0, a5 = 0.0, a6 = 0.0, a7 = 0.0;
    int64_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const double *v = values + i;
        a0 += v[0] - v[0];
        a1 += v[1] - v[1];
        a2 += v[2] - v[2];
        a3 += v[3] - v[3];
        a4 += v[4] - v[4];
        a5 += v[5] - v[5];
        a6 += v[6] - v[6];
        a7 += v[7] - v[7];
    }
    for (; i < n; i++) a0 += values[i] - values[i];
    return ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7)) == 0.0;
}

static int64_t do_steps(vk_system *s, int64_t k) {
    const double t = s->t0 + (double)k * s->h, h = s->h;
    const int64_t n = s->n_comps;
    const int64_t *const fmi = s->fmi;
    void *const *const inst = s->inst;
    const vk_fn *const step_fn = s->step_fn;
    vk_track *const track = s->track;
    int64_t c;
    for (c = 0; c < n; c++) {
        int status;
        if (track) track->instance = c;
        if (fmi[c] == 2) {
            status = ((vk_fmi2_do_step *)step_fn[c])(inst[c], t, h, 1);
        } else {
            bool event = false, terminate = false, early = false;
            double last = 0.0;
            status = ((vk_fmi3_do_step *)step_fn[c])(inst[c], t, h, true, &event, &terminate,
                                                    &early, &last);
            if (terminate) {
                /* a termination request (with OK, Warning or Discard): the importer stops */
                s->err.fmu_time = early ? last : t + h;
                return fail_fmu(s, VK_FMU_TERMINATE, k, -1, c, VK_FN_STEP, status);
            }
        }
        if (status > 1) return fail_fmu(s, VK_FMU_STATUS, k, -1, c, VK_FN_STEP, status);
    }
    return VK_OK;
}

/* Run the communication points k_begin .. k_end-1. chunk holds the profile inputs of the
 * points chunk_k0, chunk_k0 + 1, ... (n_bind values each, row-major). Returns VK_OK or the
 * error code (details in s->err). */
VK_EXPORT int64_t vk_run(vk_system *s, int64_t k_begin, int64_t k_end, const double *chunk,
                         int64_t chunk_k0, int64_t flags) {
    double *buf = s->work;
    int64_t k, i, rc;
    memset(&s->err, 0, sizeof s->err);
    for (k = k_begin; k < k_end; k++) {
        if (s->track) s->track->time = s->t0 + (double)k * s->h;
        if (s->n_bind > 0) {
            const double *row = chunk + (k - chunk_k0) * s->n_bind;
            for (i = 0; i < s->n_bind; i++) s->values[s->bind_slots[i]] = row[i];
        }
        rc = run_ops(s, 0, s->n_sched + s->n_late, k, buf);
        if (rc != VK_OK) return rc;
        /* every slot finite, as the Python path checks after the schedule */
        if (!all_finite(s->values, s->n_slots)) {
            s->err.code = VK_NONFINITE;
            s->err.step = k;
            s->err.loop = -1; /* the point's check, of every slot */
            return VK_NONFINITE;
        }
        if (flags & VK_FLAG_INIT) continue;
        if (s->rec_pos < s->n_rec && s->rec_k[s->rec_pos] == k) record(s);
        if (k == s->n_steps) break;
        rc = do_steps(s, k);
        if (rc != VK_OK) return rc;
    }
    return VK_OK;
}

/*
 * Profile splines: a B-spline of degree k (knots t[0..len_t), coefficients c[0..len_t-k-1))
 * and its derivatives nus[0..n_nu) at the n times x; derivative nus[q] at x[i] goes to
 * out[i * stride + cols[q]].
 *
 * The same operations, in the same order, as scipy.interpolate.BSpline.__call__(x, nu) with
 * extrapolate=True (scipy's fitpack::_evaluate_spline, _find_interval and _deBoor_D): the
 * knot interval l with t[l] <= x < t[l+1] is searched from the previous one, the k+1 non-zero
 * B-splines of degree k-nu come from the Cox-de Boor recursion, nu derivative steps follow,
 * and the value is 0.0 + c[l-k]*b[0] + ... + c[l]*b[k], summed left to right. So the bits are
 * scipy's (vib.kernel checks it against scipy before using it). The recursion steps that
 * several derivatives share (the first k - max(nus) ones) are done once per time, which
 * changes no operation of any of them. Each x is first clipped to [lo, hi], as
 * vib.profile.Profile.evaluate does.
 */
static inline void bspline_steps(const double *t, int64_t l, double xv, double *b,
                                 int64_t from, int64_t to) {
    /* Cox-de Boor steps from+1 .. to: b[0..to] from b[0..from] */
    int64_t j, m;
    for (j = from + 1; j <= to; j++) {
        double carry = 0.0;
        for (m = 1; m <= j; m++) {
            double tb = t[l + m], ta = t[l + m - j], w;
            if (tb == ta) {
                b[m - 1] = carry;
                carry = 0.0;
                continue;
            }
            w = b[m - 1] / (tb - ta);
            b[m - 1] = carry + w * (tb - xv);
            carry = w * (xv - ta);
        }
        b[j] = carry;
    }
}

/* The knot interval of xv: the largest l in [k, last) with t[l] <= xv, or k (scipy's
   _find_interval, which walks from the previous interval l; with fresh != 0 the start is
   bisected instead, which finds the same l). */
static int64_t find_interval(const double *t, int64_t k, int64_t last, double xv, int64_t l,
                             int fresh) {
    if (fresh) {
        int64_t a = k, z = last - 1; /* t[a] <= xv, or a == k */
        while (a < z) {
            const int64_t mid = a + (z - a + 1) / 2;
            if (t[mid] <= xv) {
                a = mid;
            } else {
                z = mid - 1;
            }
        }
        l = a;
    }
    if (!(k < l && l < last)) {
        l = k;
    }
    while (xv < t[l] && l != k) {
        l--;
    }
    l++;
    while (xv >= t[l] && l != last) {
        l++;
    }
    return l - 1;
}

/* The k+1 non-zero B-splines of degree k at xv in interval l, differentiated nus[q] times,
   into bq[q * (k + 1) .. q * (k + 1) + k] for every q (scipy's _deBoor_D per derivative; the
   first `base` = k - max(nus) standard steps, which every derivative does alike, once). */
static void basis_at(const double *t, int64_t l, double xv, int64_t k, const int64_t *nus,
                     int64_t n_nu, int64_t base, double *bq) {
    double shared[32];
    int64_t j, m, q;
    shared[0] = 1.0;
    bspline_steps(t, l, xv, shared, 0, base);
    for (q = 0; q < n_nu; q++) {
        const int64_t nu = nus[q];
        double *b = bq + q * (k + 1);
        for (j = 0; j <= base; j++) b[j] = shared[j];
        /* the remaining k - nu standard steps, then nu derivative steps */
        bspline_steps(t, l, xv, b, base, k - nu);
        for (j = k - nu + 1; j <= k; j++) {
            double carry = 0.0;
            for (m = 1; m <= j; m++) {
                double tb = t[l + m], ta = t[l + m - j], w;
                if (tb == ta) {
                    b[m - 1] = carry;
                    carry = 0.0;
                    continue;
                }
                w = (double)j * b[m - 1] / (tb - ta);
                b[m - 1] = carry - w;
                carry = w;
            }
            b[j] = carry;
        }
    }
}

/* 0.0 + c[l-k]*b[0] + ... + c[l]*b[k], summed left to right (scipy's order); the cubic and
   quintic sums (every interpolating / smoothing channel) written out, the same operations */
static inline double spline_sum(const double *c, int64_t l, int64_t k, const double *b) {
    const double *cc = c + (l - k);
    double acc = 0.0;
    int64_t j;
    switch (k) {
        case 3:
            acc = acc + cc[0] * b[0];
            acc = acc + cc[1] * b[1];
            acc = acc + cc[2] * b[2];
            return acc + cc[3] * b[3];
        case 5:
            acc = acc + cc[0] * b[0];
            acc = acc + cc[1] * b[1];
            acc = acc + cc[2] * b[2];
            acc = acc + cc[3] * b[3];
            acc = acc + cc[4] * b[4];
            return acc + cc[5] * b[5];
        default:
            break;
    }
    for (j = 0; j <= k; j++) acc = acc + cc[j] * b[j];
    return acc;
}

/* k in [0, 31], every nus[q] in [0, k], at least one interval: else 0; base: k - max(nus) */
static int spline_ok(int64_t len_t, int64_t k, const int64_t *nus, int64_t n_nu, int64_t *base) {
    int64_t q;
    if (k < 0 || k > 31 || len_t - k - 1 <= k || n_nu < 1) return 0;
    *base = k;
    for (q = 0; q < n_nu; q++) {
        if (nus[q] < 0 || nus[q] > k) return 0;
        if (k - nus[q] < *base) *base = k - nus[q];
    }
    return 1;
}

VK_EXPORT void vk_bspline(const double *t, int64_t len_t, const double *c, int64_t k,
                          const int64_t *nus, int64_t n_nu, const double *x, int64_t n,
                          double lo, double hi, double *out, const int64_t *cols,
                          int64_t stride) {
    double bq[32 * 32];
    const int64_t last = len_t - k - 1; /* t[last] is the right end of the base interval */
    int64_t l = k, i, q, base = k;
    if (n_nu > 32 || !spline_ok(len_t, k, nus, n_nu, &base)) {
        return;
    }
    for (i = 0; i < n; i++) {
        double xv = x[i];
        if (xv < lo) {
            xv = lo;
        }
        if (xv > hi) {
            xv = hi;
        }
        if (xv != xv) {
            for (q = 0; q < n_nu; q++) out[i * stride + cols[q]] = xv;
            continue;
        }
        l = find_interval(t, k, last, xv, l, i == 0);
        basis_at(t, l, xv, k, nus, n_nu, base, bq);
        for (q = 0; q < n_nu; q++) out[i * stride + cols[q]] = spline_sum(c, l, k, bq + q * (k + 1));
    }
}

/*
 * A chunk of profile inputs in one call: vib.stepping.profile_inputs, the same bits.
 *
 * out is n x width (row-major), one column per profile binding. Before the call the caller
 * has written the raw (unscaled) values of the columns it evaluates itself (linear channels,
 * derivatives that are zero, ...); the call writes the raw values of
 *   - the spline groups: the channels that share one knot vector and degree (every
 *     interpolating channel of a profile sampled at one rate). The B-splines at a time do
 *     not depend on the coefficients, so each group computes them once per time and
 *     derivative (basis_at, as vk_bspline does) and each member channel only sums its
 *     coefficients against them (spline_sum): the operations of vk_bspline / scipy for every
 *     member, done once instead of once per member;
 *   - the held channels: the last sample j with times[j] <= x (0 before the first; a NaN x
 *     sorts after every sample), i.e. numpy's values[clip(searchsorted(times, x,
 *     side="right") - 1, 0, n - 1)]: no arithmetic, the bits are the samples';
 * then scales every column as profile_inputs does: out[:, j] = raw[:, src[j]] * a[j] + b[j]
 * (src[j] <= j: a binding whose (channel, derivative) an earlier one has evaluated takes
 * that one's raw value; two roundings, as numpy's out *= a; out += b). Row blocks of
 * VK_INPUT_BLOCK keep the rows in cache between the passes.
 *
 * Times are clipped to [lo, hi] for the splines (vib.profile.Profile.evaluate clips); state
 * holds n_groups + n_holds search positions (scratch, any content).
 */
#define VK_GROUP_WIDTH 6 /* len_t k nu_off n_nu member_off n_members */
#define VK_INPUT_BLOCK 256

typedef struct vk_inputs {
    int64_t width;
    const int64_t *src;
    double lo;
    double hi;
    int64_t n_groups;
    const int64_t *groups;
    const double *const *knots;   /* per group */
    const int64_t *nus;           /* per group, from nu_off: the derivatives its members need */
    const double *const *coefs;   /* per member */
    const int64_t *member_q;      /* per member: which of its group's nus */
    const int64_t *member_col;    /* per member: its column in out */
    int64_t n_holds;
    const double *const *hold_t;  /* per held channel: sample times (sorted), samples */
    const double *const *hold_v;
    const int64_t *hold_n;
    const int64_t *hold_col;
} vk_inputs;

VK_EXPORT int64_t vk_sizeof_inputs(void) { return (int64_t)sizeof(vk_inputs); }

/* The first index in [0, n) with times[index] > xv (n if none; NaN sorts last), searched
   from pos, the answer for the previous time (a short walk when the times ascend). */
static int64_t hold_search(const double *times, int64_t n, double xv, int64_t pos) {
    int64_t lo = 0, hi = n, steps;
    if (xv != xv) return n;
    if (pos < 0 || pos > n) pos = 0;
    if (pos > 0 && !(times[pos - 1] <= xv)) {
        hi = pos - 1; /* the time went back: the answer is below pos */
    } else {
        for (steps = 0; steps < 8 && pos < n && times[pos] <= xv; steps++) pos++;
        if (pos == n || !(times[pos] <= xv)) return pos;
        lo = pos + 1;
    }
    while (lo < hi) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (times[mid] <= xv) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo;
}

static void group_rows(const vk_inputs *p, int64_t g, const double *x, int64_t r0, int64_t r1,
                       double *out, int64_t *l_state, int fresh) {
    const int64_t *gd = p->groups + g * VK_GROUP_WIDTH;
    const int64_t len_t = gd[0], k = gd[1], n_nu = gd[3], m0 = gd[4], n_m = gd[5];
    const int64_t *nus = p->nus + gd[2];
    const double *t = p->knots[g];
    const int64_t last = len_t - k - 1;
    double bq[32 * 32];
    int64_t i, m, base = k, l = fresh ? k : *l_state;
    if (n_nu > 32 || !spline_ok(len_t, k, nus, n_nu, &base)) return;
    for (i = r0; i < r1; i++) {
        double *row = out + i * p->width;
        double xv = x[i];
        if (xv < p->lo) xv = p->lo;
        if (xv > p->hi) xv = p->hi;
        if (xv != xv) {
            for (m = m0; m < m0 + n_m; m++) row[p->member_col[m]] = xv;
            continue;
        }
        l = find_interval(t, k, last, xv, l, fresh && i == r0);
        basis_at(t, l, xv, k, nus, n_nu, base, bq);
        for (m = m0; m < m0 + n_m; m++) {
            row[p->member_col[m]] = spline_sum(p->coefs[m], l, k, bq + p->member_q[m] * (k + 1));
        }
    }
    *l_state = l;
}

VK_EXPORT void vk_profile_inputs(const vk_inputs *p, const double *x, int64_t n, const double *a,
                                 const double *b, double *out, int64_t *state) {
    int64_t r0, r1, g, h, i, j;
    for (r0 = 0; r0 < n; r0 = r1) {
        r1 = r0 + VK_INPUT_BLOCK < n ? r0 + VK_INPUT_BLOCK : n;
        for (g = 0; g < p->n_groups; g++) group_rows(p, g, x, r0, r1, out, state + g, r0 == 0);
        for (h = 0; h < p->n_holds; h++) {
            const double *times = p->hold_t[h], *values = p->hold_v[h];
            const int64_t ns = p->hold_n[h], col = p->hold_col[h];
            int64_t pos = r0 == 0 ? 0 : state[p->n_groups + h];
            if (ns < 1) continue;
            for (i = r0; i < r1; i++) {
                int64_t at;
                pos = hold_search(times, ns, x[i], pos);
                at = pos - 1;
                out[i * p->width + col] = values[at < 0 ? 0 : at];
            }
            state[p->n_groups + h] = pos;
        }
        /* scale, last column first: a column's source (<= it) is still raw when read */
        for (i = r0; i < r1; i++) {
            double *row = out + i * p->width;
            for (j = p->width - 1; j >= 0; j--) row[j] = row[p->src[j]] * a[j] + b[j];
        }
    }
}
