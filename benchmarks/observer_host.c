/* The Observer FMU driven from C, as a C master would (benchmarks/bench_observer.py compiles and runs it):
 *
 *   observer_host LIBRARY GUID RESOURCE_URI SAMPLES DT VR_IN(4) VR_OUT(4)
 *
 * per sample sets the four inputs (a drilling-like level and a tone), gets the four estimates and steps by
 * DT; prints the wall time and the processor time per sample (s, %.6e: on a shared machine the wall time
 * also counts the time the process waited for a core) and the last estimates. Exit status 1 on any failure. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env, (void)category;
    if (status >= fmi2Error) fprintf(stderr, "%s: %s\n", instance, message);
}

#define GET(type, name) ((type)dlsym(library, #name))

int main(int argc, char **argv) {
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference in[4], out[4];
    double dt, values[4], estimates[4], wall, cpu;
    clock_t cpu_start;
    long samples, k;
    struct timespec start, end;
    void *library;
    fmi2Component c;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    int i;
    if (argc != 14) {
        fprintf(stderr, "usage: %s LIBRARY GUID RESOURCE_URI SAMPLES DT VR_IN(4) VR_OUT(4)\n", argv[0]);
        return 1;
    }
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) return fprintf(stderr, "%s\n", dlerror()), 1;
    samples = atol(argv[4]);
    dt = strtod(argv[5], NULL);
    for (i = 0; i < 4; i++) in[i] = (fmi2ValueReference)atoi(argv[6 + i]), out[i] = (fmi2ValueReference)atoi(argv[10 + i]);
    c = GET(fmi2InstantiateTYPE *, fmi2Instantiate)("host", fmi2CoSimulation, argv[2], argv[3], &callbacks, 0, 0);
    if (!c || GET(fmi2SetupExperimentTYPE *, fmi2SetupExperiment)(c, 0, 0, 0.0, 0, 0) != fmi2OK ||
        GET(fmi2EnterInitializationModeTYPE *, fmi2EnterInitializationMode)(c) != fmi2OK ||
        GET(fmi2ExitInitializationModeTYPE *, fmi2ExitInitializationMode)(c) != fmi2OK)
        return fprintf(stderr, "initialization failed\n"), 1;
    set_real = GET(fmi2SetRealTYPE *, fmi2SetReal);
    get_real = GET(fmi2GetRealTYPE *, fmi2GetReal);
    do_step = GET(fmi2DoStepTYPE *, fmi2DoStep);
    clock_gettime(CLOCK_MONOTONIC, &start);
    cpu_start = clock();
    for (k = 0; k < samples; k++) {
        double tone = (double)(k % 1000) / 1000.0 - 0.5;
        values[0] = 1.2e5 + 3e4 * tone, values[1] = 0.01 + 0.02 * tone;
        values[2] = 8e3 + 2e3 * tone, values[3] = 5.0 + 1.5 * tone;
        if (set_real(c, in, 4, values) != fmi2OK || get_real(c, out, 4, estimates) != fmi2OK ||
            do_step(c, k * dt, dt, fmi2True) != fmi2OK)
            return fprintf(stderr, "sample %ld failed\n", k), 1;
    }
    cpu = (double)(clock() - cpu_start) / CLOCKS_PER_SEC;
    clock_gettime(CLOCK_MONOTONIC, &end);
    wall = (double)(end.tv_sec - start.tv_sec) + 1e-9 * (double)(end.tv_nsec - start.tv_nsec);
    printf("%.6e %.6e %.17g %.17g\n", wall / (double)samples, cpu / (double)samples, estimates[0], estimates[1]);
    GET(fmi2FreeInstanceTYPE *, fmi2FreeInstance)(c);
    return 0;
}
