/*
 * Plain C co-simulation driver: the physical limit that bench/overhead.py compares vib with.
 *
 * It dlopens the FMU binaries (one extracted copy per instance, as vib does), instantiates
 * them through their FMI 2 or FMI 3 functions and runs one of the two benchmark systems with
 * the same FMI calls, in the same order, as vib's schedule for them:
 *
 *   chain  N ElectricLoads, l1.P_demand <- profile, l(i+1).P_demand <- l(i).P_el;
 *          per point and instance: set P_demand, get (P_el, I_bus); then doStep of every one.
 *   loop   a Generator and N-1 ElectricLoads on one bus (gen.I_load <- sum of I_bus,
 *          loads' V_bus <- gen.V_bus, loads' P_demand <- profile): Newton on the tear
 *          variable x = gen.I_load with vib's rules (forward-difference Jacobian,
 *          dx = 1.49e-8 max(1, |x|), kept while the residual halves, Broyden update,
 *          |r| <= atol + rtol max(|x|, |x + r|)). One residual: gen set I_load, get
 *          (V_bus, P_el, P_loss, P_shaft, tau_shaft); every load set (P_demand, V_bus), get
 *          (I_bus, P_el) (vib's schedule reads the outputs needed only after the loop in the
 *          body's exchanges: the last residual is at the solution); then doStep.
 *
 * The work vib does per point, and no more (option --bare: the profile precomputed before the
 * timed loop and nothing recorded, as before; kept for comparison):
 *   - the profile is evaluated at every point inside the timed loop (the same functions of
 *     t_k = k h as bench/overhead.py's AnalyticProfile, libm's sin);
 *   - every point is recorded into a result buffer allocated inside the timed loop (fresh
 *     pages, as vib's record): the time and every value vib records (each FMU variable that
 *     vib has a slot for, the bus node; for the loop also the Newton iterations, the loop's
 *     |residual| and the node residual), one row per point.
 * Only the stepping loop is timed, in CPU time of the thread (the machine is shared; wall
 * time would count other processes).
 * usage: c_driver chain|loop FMI N_STEPS STEP LIB_ELECTRICLOAD... [--gen LIB_GENERATOR] [--bare]
 *        each LIB is "<path to .so>|<resource URI>|<guid/token>"
 * prints: ns_per_fmu_step=<ns> mean_iterations=<it> checksum=<sum of the last outputs>
 */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* madvise, MADV_HUGEPAGE */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

typedef struct {
    void *dll;
    void *c;
    int fmi;
    fmi2SetRealTYPE *set2;
    fmi2GetRealTYPE *get2;
    fmi2DoStepTYPE *step2;
    fmi3SetFloat64TYPE *set3;
    fmi3GetFloat64TYPE *get3;
    fmi3DoStepTYPE *step3;
} Inst;

static void die(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(2);
}

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                    fmi2String message, ...) {
    (void)env;
    if (status > fmi2Warning) fprintf(stderr, "%s [%s]: %s\n", name, category, message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    if (status > fmi3Warning) fprintf(stderr, "[%s]: %s\n", category, message);
}

static void *sym(void *dll, const char *name) {
    void *p = dlsym(dll, name);
    if (p == NULL) die("symbol %s not found", name);
    return p;
}

/* ISO C forbids casting void* to a function pointer; go through memcpy */
#define LOAD(dst, dll, name) do { void *p_ = sym(dll, name); memcpy(&(dst), &p_, sizeof p_); } while (0)

static fmi2CallbackFunctions callbacks2 = {logger2, calloc, free, NULL, NULL};

static void open_instance(Inst *in, const char *spec, int fmi, const char *name, double stop) {
    char buf[4096], *path, *uri, *token;
    strncpy(buf, spec, sizeof buf - 1);
    buf[sizeof buf - 1] = 0;
    path = strtok(buf, "|");
    uri = strtok(NULL, "|");
    token = strtok(NULL, "|");
    if (path == NULL || uri == NULL || token == NULL) die("bad instance spec %s", spec);
    in->dll = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (in->dll == NULL) die("dlopen %s: %s", path, dlerror());
    in->fmi = fmi;
    if (fmi == 2) {
        fmi2InstantiateTYPE *inst;
        fmi2SetupExperimentTYPE *setup;
        fmi2EnterInitializationModeTYPE *enter;
        fmi2ExitInitializationModeTYPE *exit_;
        LOAD(inst, in->dll, "fmi2Instantiate");
        LOAD(setup, in->dll, "fmi2SetupExperiment");
        LOAD(enter, in->dll, "fmi2EnterInitializationMode");
        LOAD(exit_, in->dll, "fmi2ExitInitializationMode");
        LOAD(in->set2, in->dll, "fmi2SetReal");
        LOAD(in->get2, in->dll, "fmi2GetReal");
        LOAD(in->step2, in->dll, "fmi2DoStep");
        in->c = inst(name, fmi2CoSimulation, token, uri, &callbacks2, fmi2False, fmi2False);
        if (in->c == NULL) die("fmi2Instantiate %s failed", name);
        if (setup(in->c, fmi2False, 0.0, 0.0, fmi2True, stop) > fmi2Warning) die("setup %s", name);
        if (enter(in->c) > fmi2Warning) die("enter %s", name);
        if (exit_(in->c) > fmi2Warning) die("exit %s", name);
    } else {
        fmi3InstantiateCoSimulationTYPE *inst;
        fmi3EnterInitializationModeTYPE *enter;
        fmi3ExitInitializationModeTYPE *exit_;
        LOAD(inst, in->dll, "fmi3InstantiateCoSimulation");
        LOAD(enter, in->dll, "fmi3EnterInitializationMode");
        LOAD(exit_, in->dll, "fmi3ExitInitializationMode");
        LOAD(in->set3, in->dll, "fmi3SetFloat64");
        LOAD(in->get3, in->dll, "fmi3GetFloat64");
        LOAD(in->step3, in->dll, "fmi3DoStep");
        in->c = inst(name, token, uri, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0, NULL, logger3, NULL);
        if (in->c == NULL) die("fmi3InstantiateCoSimulation %s failed", name);
        if (enter(in->c, fmi3False, 0.0, 0.0, fmi3True, stop) > fmi3Warning) die("enter %s", name);
        if (exit_(in->c) > fmi3Warning) die("exit %s", name);
    }
}

static void set(Inst *in, const unsigned *vr, size_t n, const double *v) {
    int s = in->fmi == 2 ? in->set2(in->c, vr, n, v) : in->set3(in->c, vr, n, v, n);
    if (s > 1) die("set failed");
}

static void get(Inst *in, const unsigned *vr, size_t n, double *v) {
    int s = in->fmi == 2 ? in->get2(in->c, vr, n, v) : in->get3(in->c, vr, n, v, n);
    if (s > 1) die("get failed");
}

static void step(Inst *in, double t, double h) {
    int s;
    if (in->fmi == 2) {
        s = in->step2(in->c, t, h, fmi2True);
    } else {
        fmi3Boolean ev, term, early;
        fmi3Float64 last;
        s = in->step3(in->c, t, h, fmi3True, &ev, &term, &early, &last);
    }
    if (s > 1) die("doStep failed at t=%g", t);
}

/* value references (fmus/ElectricLoad/config.h, fmus/Generator/config.h) */
static const unsigned L_P_DEMAND = 1;
static const unsigned G_I_LOAD = 1;
static const unsigned L_SET[2] = {1, 2};     /* P_demand, V_bus */
static const unsigned L_GET[2] = {3, 4};     /* P_el, I_bus */
static const unsigned L_BODY[2] = {4, 3};    /* I_bus, P_el */
static const unsigned G_BODY[5] = {3, 4, 5, 6, 7}; /* V_bus, P_el, P_loss, P_shaft, tau_shaft */

typedef struct {
    Inst *gen, *loads;
    int n_loads;
    const double *p; /* n_loads demands at this point */
    double v_bus;
    double *i_bus;   /* n_loads: each load's I_bus at the last residual */
    double *p_el;    /* n_loads: each load's P_el at the last residual */
    double gen_out[4]; /* the generator's P_el, P_loss, P_shaft, tau_shaft at the last residual */
    double sum;      /* the bus node at the last residual */
} Bus;

static double residual(Bus *b, double x) {
    double sum = 0.0, in[2], out[5];
    int i;
    set(b->gen, &G_I_LOAD, 1, &x);
    get(b->gen, G_BODY, 5, out);
    b->v_bus = out[0];
    memcpy(b->gen_out, out + 1, sizeof b->gen_out);
    for (i = 0; i < b->n_loads; i++) {
        in[0] = b->p[i];
        in[1] = b->v_bus;
        set(&b->loads[i], L_SET, 2, in);
        get(&b->loads[i], L_BODY, 2, out);
        b->i_bus[i] = out[0];
        b->p_el[i] = out[1];
        sum += out[0];
    }
    b->sum = sum;
    return sum - x;
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); /* CPU time: robust to other processes */
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* the profile of bench/overhead.py at t = k h: chain_demand, or the loop's demand of load i of m */
static double chain_demand(double t) { return 20e3 + 5e3 * sin(3.0 * t); }
static double loop_demand(double t, int i, int m) { return (60e3 + 2e3 * sin(3.0 * t + i)) / m; }

/* the result buffer: rows of `width` doubles, allocated inside the timed loop (fresh pages),
   as numpy allocates vib's record: malloc, and from 4 MiB on transparent huge pages asked for
   (numpy's indicate_hugepages in its allocator) */
static double *result_rows(long n_rows, int width) {
    size_t size = sizeof(double) * (size_t)n_rows * (size_t)width;
    double *r = malloc(size);
    if (r == NULL) die("out of memory for the record");
#ifdef MADV_HUGEPAGE
    if (size >= ((size_t)1 << 22)) {
        size_t offset = 4096u - (size_t)((uintptr_t)r % 4096u);
        (void)madvise((char *)r + offset, size - offset, MADV_HUGEPAGE);
    }
#endif
    return r;
}

int main(int argc, char **argv) {
    const char *mode;
    int fmi, i, n_inst = 0, bare = 0;
    long n_steps, k;
    double h, stop, t0, t1, checksum = 0.0, total_iterations = 0.0;
    const char *specs[256], *gen_spec = NULL;
    Inst inst[256], gen;
    char name[32];
    double *rec = NULL;
    if (argc < 6) die("usage: c_driver chain|loop FMI N_STEPS STEP LIB... [--gen LIB] [--bare]");
    mode = argv[1];
    fmi = atoi(argv[2]);
    n_steps = atol(argv[3]);
    h = atof(argv[4]);
    for (i = 5; i < argc; i++) {
        if (strcmp(argv[i], "--gen") == 0 && i + 1 < argc) {
            gen_spec = argv[++i];
        } else if (strcmp(argv[i], "--bare") == 0) {
            bare = 1;
        } else if (n_inst < 256) {
            specs[n_inst++] = argv[i];
        }
    }
    stop = (double)n_steps * h;
    for (i = 0; i < n_inst; i++) {
        snprintf(name, sizeof name, "l%d", i + 1);
        open_instance(&inst[i], specs[i], fmi, name, stop);
    }

    if (strcmp(mode, "chain") == 0) {
        /* a row: t, then per load P_demand, V_bus (unconnected: its start value), P_el, I_bus */
        const int width = 1 + 4 * n_inst;
        double *profile = NULL;
        double in, out[2];
        if (bare) {
            profile = malloc(sizeof(double) * (size_t)(n_steps + 1));
            if (profile == NULL) die("out of memory");
            for (k = 0; k <= n_steps; k++) profile[k] = chain_demand(k * h);
        }
        t0 = now();
        if (!bare) rec = result_rows(n_steps + 1, width);
        for (k = 0; k <= n_steps; k++) {
            double t = 0.0 + (double)k * h, *row = rec != NULL ? rec + k * width : NULL;
            in = bare ? profile[k] : chain_demand(t);
            if (row != NULL) row[0] = t;
            for (i = 0; i < n_inst; i++) {
                set(&inst[i], &L_P_DEMAND, 1, &in);
                get(&inst[i], L_GET, 2, out);
                if (row != NULL) {
                    row[1 + 4 * i] = in;
                    row[2 + 4 * i] = 0.0;
                    row[3 + 4 * i] = out[0];
                    row[4 + 4 * i] = out[1];
                }
                in = out[0];
            }
            checksum += in;
            if (k == n_steps) break;
            for (i = 0; i < n_inst; i++) step(&inst[i], t, h);
        }
        t1 = now();
        free(profile);
        printf("ns_per_fmu_step=%.3f mean_iterations=0 checksum=%.17g\n",
               1e9 * (t1 - t0) / ((double)(n_steps + 1) * n_inst), checksum);
    } else if (strcmp(mode, "loop") == 0) {
        /* a row: t; gen I_load, omega (unconnected), V_bus, P_el, P_loss, P_shaft, tau_shaft;
           per load P_demand, V_bus, P_el, I_bus; the bus; iterations, |residual|, node residual */
        const int width = 1 + 7 + 4 * n_inst + 1 + 3;
        double *profile = NULL, *p_now = malloc(sizeof(double) * (size_t)n_inst);
        double *i_bus = malloc(sizeof(double) * (size_t)n_inst), *p_el = malloc(sizeof(double) * (size_t)n_inst);
        double x = 0.0, jac = 0.0, out[4];
        const double rtol = 1e-10, atol = 1e-12;
        int has_jac = 0;
        Bus bus;
        if (gen_spec == NULL) die("loop needs --gen");
        if (p_now == NULL || i_bus == NULL || p_el == NULL) die("out of memory");
        open_instance(&gen, gen_spec, fmi, "gen", stop);
        if (bare) {
            profile = malloc(sizeof(double) * (size_t)(n_steps + 1) * (size_t)n_inst);
            if (profile == NULL) die("out of memory");
            for (k = 0; k <= n_steps; k++)
                for (i = 0; i < n_inst; i++) profile[k * n_inst + i] = loop_demand(k * h, i, n_inst);
        }
        bus.gen = &gen;
        bus.loads = inst;
        bus.n_loads = n_inst;
        bus.i_bus = i_bus;
        bus.p_el = p_el;
        t0 = now();
        if (!bare) rec = result_rows(n_steps + 1, width);
        for (k = 0; k <= n_steps; k++) {
            double t = 0.0 + (double)k * h, r, prev_norm = INFINITY, *row;
            int iterations = 0, fresh = 0;
            if (bare) {
                bus.p = profile + k * n_inst;
            } else {
                for (i = 0; i < n_inst; i++) p_now[i] = loop_demand(t, i, n_inst);
                bus.p = p_now;
            }
            r = residual(&bus, x);
            while (!(fabs(r) <= atol + rtol * fmax(fabs(x), fabs(x + r)))) {
                double norm = fabs(r), dx, r_new;
                if (iterations >= 50) die("loop did not converge at t=%g", t);
                if (!has_jac || (iterations > 0 && norm > 0.5 * prev_norm && !fresh)) {
                    double d = 1.49e-8 * fmax(1.0, fabs(x));
                    jac = (residual(&bus, x + d) - r) / d;
                    has_jac = 1;
                    fresh = 1;
                } else {
                    fresh = 0;
                }
                prev_norm = norm;
                dx = -r / jac;
                x += dx;
                r_new = residual(&bus, x);
                jac += ((r_new - r) - jac * dx) * dx / (dx * dx);
                r = r_new;
                iterations++;
            }
            total_iterations += iterations;
            memcpy(out, bus.gen_out, sizeof out); /* read with the last residual, at the solution */
            checksum += out[0];
            if (rec != NULL) {
                row = rec + k * width;
                row[0] = t;
                row[1] = x;
                row[2] = 0.0;
                row[3] = bus.v_bus;
                row[4] = out[0];
                row[5] = out[1];
                row[6] = out[2];
                row[7] = out[3];
                for (i = 0; i < n_inst; i++) {
                    row[8 + 4 * i] = bus.p[i];
                    row[9 + 4 * i] = bus.v_bus;
                    row[10 + 4 * i] = p_el[i];
                    row[11 + 4 * i] = i_bus[i];
                }
                row[8 + 4 * n_inst] = bus.sum;
                row[9 + 4 * n_inst] = (double)iterations;
                row[10 + 4 * n_inst] = fabs(r);
                row[11 + 4 * n_inst] = fabs(bus.sum - x);
            }
            if (k == n_steps) break;
            step(&gen, t, h);
            for (i = 0; i < n_inst; i++) step(&inst[i], t, h);
        }
        t1 = now();
        free(profile);
        free(p_now);
        free(i_bus);
        free(p_el);
        printf("ns_per_fmu_step=%.3f mean_iterations=%.4f checksum=%.17g\n",
               1e9 * (t1 - t0) / ((double)(n_steps + 1) * (n_inst + 1)),
               total_iterations / (double)(n_steps + 1), checksum);
    } else {
        die("unknown mode %s", mode);
    }
    if (rec != NULL) {
        /* read the record back outside the timed loop, so that it cannot be optimised away */
        double s = 0.0;
        for (k = 0; k <= n_steps; k += 997) s += rec[k];
        if (s != s) fputc(' ', stderr);
        free(rec);
    }
    return 0;
}
