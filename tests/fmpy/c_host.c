/* A minimal FMI 2.0 CS importer in C (no Python in the process): loads SurfaceGrinder.fmu's
 * binary, sets contactStiffness, runs 80 steps of 0.5 ms (the wheel at mid-workpiece in the
 * first pass) and prints Fn. Usage: c_host BINARY GUID RESOURCE_URI VR_FN VR_KC KC.
 * test_machine_coupling.py builds and runs it to check how another importer runs the FMU. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *Component;
typedef unsigned int ValueReference;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void *stepFinished;
    void *componentEnvironment;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    va_list args;
    va_start(args, message);
    printf("log %s %d: ", name, status);
    vprintf(message, args);
    printf("\n");
    va_end(args);
}

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: c_host BINARY GUID RESOURCE_URI VR_FN VR_KC KC\n");
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        printf("dlopen failed: %s\n", dlerror());
        return 1;
    }
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) =
        dlsym(lib, "fmi2Instantiate");
    int (*setup)(Component, int, double, double, int, double) = dlsym(lib, "fmi2SetupExperiment");
    int (*enter)(Component) = dlsym(lib, "fmi2EnterInitializationMode");
    int (*leave)(Component) = dlsym(lib, "fmi2ExitInitializationMode");
    int (*step)(Component, double, double, int) = dlsym(lib, "fmi2DoStep");
    int (*get_real)(Component, const ValueReference *, size_t, double *) = dlsym(lib, "fmi2GetReal");
    int (*set_real)(Component, const ValueReference *, size_t, const double *) = dlsym(lib, "fmi2SetReal");
    Callbacks callbacks = {logger, calloc, free, NULL, NULL};
    Component c = instantiate("machine", 1, argv[2], argv[3], &callbacks, 0, 1);
    if (!c) {
        printf("fmi2Instantiate failed\n");
        return 1;
    }
    ValueReference fn = (ValueReference)atoi(argv[4]), kc = (ValueReference)atoi(argv[5]);
    double stiffness = atof(argv[6]), force = -1.0, t = 0.0;
    int status = setup(c, 0, 0.0, 0.0, 0, 0.0); /* one call per statement: C leaves the order of | open */
    status |= enter(c);
    status |= leave(c);
    status |= set_real(c, &kc, 1, &stiffness);
    for (int i = 0; i < 80; i++, t += 5e-4) status |= step(c, t, 5e-4, 1);
    status |= get_real(c, &fn, 1, &force);
    printf("status %d Fn %.17g\n", status, force);
    return status != 0;
}
