/* The machine's limits that bound the FMU's hot loops (benchmarks/bench_machine.py compiles and runs it):
 *
 *   machine_limits
 *
 * prints, one per line, "name value unit":
 *   triad_<KB>  the bandwidth of a = b + s c over three arrays of <KB> KiB in all, GB/s (24 bytes
 *               per element: two loads and a store), from L1-sized to DRAM-sized;
 *   mul_add     the rate of independent multiplies and adds (x = x a + b, unfused as the FMU's
 *               ISO C build computes them), Gflop/s, in the widest vectors the CPU has;
 *   clock       the core clock from a chain of dependent integer adds, GHz.
 * CPU time of the thread (the machine is shared: not the time other processes had the core), best
 * of 5 runs each. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define WIDE_VECTORS __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define WIDE_VECTORS
#endif

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); /* CPU time: not the time other processes took */
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

WIDE_VECTORS static void triad(double *restrict a, const double *restrict b, const double *restrict c, double s,
                               long n) {
    long i;
    for (i = 0; i < n; i++) a[i] = b[i] + s * c[i];
}

/* 128 independent chains x = x a + b (16 vectors of 8 lanes, enough to fill every vector pipe through
 * the latency of a multiply and an add), `iterations` times; x in and out. */
typedef double Lanes __attribute__((vector_size(8 * sizeof(double))));
WIDE_VECTORS static void mul_add(double *restrict x, double a, double b, long iterations) {
    Lanes v[16];
    long k;
    int i;
    memcpy(v, x, sizeof v);
    for (k = 0; k < iterations; k++)
        for (i = 0; i < 16; i++) v[i] = v[i] * a + b;
    memcpy(x, v, sizeof v);
}

static double best_of_5(double (*run)(void *), void *arg) {
    double best = 1e300;
    int r;
    for (r = 0; r < 5; r++) {
        double t = run(arg);
        if (t < best) best = t;
    }
    return best;
}

#define MUL_ADD_ITERATIONS 10000000L

typedef struct {
    double *a, *b, *c;
    long n, repeats;
} Triad;

static double run_triad(void *arg) {
    Triad *t = (Triad *)arg;
    double start = now();
    long k;
    for (k = 0; k < t->repeats; k++) triad(t->a, t->b, t->c, 1.0 + 1e-9 * (double)k, t->n);
    return now() - start;
}

static double run_mul_add(void *arg) {
    double *x = (double *)arg, start = now();
    mul_add(x, 0.999999, 1e-7, MUL_ADD_ITERATIONS);
    return now() - start;
}

static double run_clock(void *arg) {
    long n = *(long *)arg, i, counter = 0;
    double start = now();
    for (i = 0; i < n; i++) __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(counter));
    return now() - start;
}

int main(void) {
    static const long kib[] = {24, 96, 240, 768, 3072, 98304};
    double x[128];
    long s, i, clock_loops = 200000000;
    for (s = 0; s < (long)(sizeof kib / sizeof kib[0]); s++) {
        Triad t;
        t.n = kib[s] * 1024 / 24;
        t.repeats = 2000000000L / (t.n * 24) + 1;
        t.a = malloc(8 * t.n), t.b = malloc(8 * t.n), t.c = malloc(8 * t.n);
        if (!t.a || !t.b || !t.c) return 1;
        for (i = 0; i < t.n; i++) t.a[i] = 0, t.b[i] = (double)i, t.c[i] = 1;
        printf("triad_%ld %.1f GB/s\n", kib[s], 24.0 * t.n * t.repeats / best_of_5(run_triad, &t) / 1e9);
        free(t.a), free(t.b), free(t.c);
    }
    for (i = 0; i < 128; i++) x[i] = (double)i;
    printf("mul_add %.1f Gflop/s\n", 2.0 * 128 * MUL_ADD_ITERATIONS / best_of_5(run_mul_add, x) / 1e9);
    printf("clock %.2f GHz\n", 4.0 * clock_loops / best_of_5(run_clock, &clock_loops) / 1e9);
    return 0;
}
