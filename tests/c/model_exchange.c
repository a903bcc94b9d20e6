/* FlexibleLink as a Model Exchange FMU from C: the ten Model Exchange
 * functions and fmi2GetDirectionalDerivative resolved into the official
 * types of fmi2FunctionTypes.h, then
 *   lifecycle: LIFECYCLES Model Exchange lifecycles (instantiate, initialize,
 *     event iteration, continuous-time mode, explicit Euler steps through
 *     fmi2SetTime/fmi2SetContinuousStates/fmi2GetDerivatives, a directional
 *     derivative, a refused wrong nx that enters the error state, reset,
 *     initialize again, terminate, free), meant to run under valgrind
 *     memcheck (c.mk);
 *   threads: THREADS threads each integrating their own instance with its
 *     own parameters, compared bit for bit with the same integrations run
 *     one after another.
 * Exit status 1 on any failed expectation.
 *
 * Usage: model_exchange lifecycle|threads PLANT_SO */

#define _POSIX_C_SOURCE 200809L

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_api.h"

#define LIFECYCLES 200
#define THREADS 8
#define NX 10
#define H 1e-5
#define STEPS 2000

/* Value references from modelDescription/FlexibleLink.xml. */
#define VR_N_MODES 0
#define VR_THETA_START 8
#define VR_U 100
#define VR_THETA 200
#define VR_DER_THETA_DOT 231

typedef struct {
    Fmi2Api common;
    fmi2SetTimeTYPE *SetTime;
    fmi2SetContinuousStatesTYPE *SetContinuousStates;
    fmi2GetContinuousStatesTYPE *GetContinuousStates;
    fmi2GetDerivativesTYPE *GetDerivatives;
    fmi2GetNominalsOfContinuousStatesTYPE *GetNominalsOfContinuousStates;
    fmi2GetEventIndicatorsTYPE *GetEventIndicators;
    fmi2EnterEventModeTYPE *EnterEventMode;
    fmi2NewDiscreteStatesTYPE *NewDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *EnterContinuousTimeMode;
    fmi2CompletedIntegratorStepTYPE *CompletedIntegratorStep;
} MeApi;

static MeApi api;
static int failures;
static pthread_mutex_t failures_lock = PTHREAD_MUTEX_INITIALIZER;

static void check(int ok, const char *what)
{
    if (!ok) {
        pthread_mutex_lock(&failures_lock);
        failures++;
        pthread_mutex_unlock(&failures_lock);
        fprintf(stderr, "FAILED: %s\n", what);
    }
}

static void quiet_logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                         fmi2String category, fmi2String message, ...)
{
    (void)env; (void)instance; (void)status; (void)category; (void)message;
}

static int load(const char *library)
{
    if (fmi2_api_load(library, &api.common) != 0) {
        return -1;
    }
#define RESOLVE(name)                                                        \
    api.name = (fmi2##name##TYPE *)dlsym(api.common.handle, "fmi2" #name); \
    if (!api.name) {                                                         \
        fprintf(stderr, "missing fmi2" #name "\n");                          \
        return -1;                                                           \
    }
    RESOLVE(SetTime) RESOLVE(SetContinuousStates) RESOLVE(GetContinuousStates)
    RESOLVE(GetDerivatives) RESOLVE(GetNominalsOfContinuousStates) RESOLVE(GetEventIndicators)
    RESOLVE(EnterEventMode) RESOLVE(NewDiscreteStates) RESOLVE(EnterContinuousTimeMode)
    RESOLVE(CompletedIntegratorStep)
#undef RESOLVE
    return 0;
}

static const fmi2CallbackFunctions CALLBACKS = {quiet_logger, calloc, free, NULL, NULL};

/* Instantiates as Model Exchange, sets n_modes and u, initializes and enters
 * continuous-time mode; NULL on failure. */
static fmi2Component start(const char *name, fmi2Integer n_modes, fmi2Real u)
{
    fmi2Component c = api.common.Instantiate(name, fmi2ModelExchange, PLANT_GUID, NULL,
                                             &CALLBACKS, fmi2False, fmi2False);
    if (!c) {
        return NULL;
    }
    fmi2ValueReference vr_n = VR_N_MODES, vr_u = VR_U;
    fmi2EventInfo info;
    int ok = api.common.SetInteger(c, &vr_n, 1, &n_modes) == fmi2OK
             && api.common.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK
             && api.common.EnterInitializationMode(c) == fmi2OK
             && api.common.SetReal(c, &vr_u, 1, &u) == fmi2OK
             && api.common.ExitInitializationMode(c) == fmi2OK
             && api.NewDiscreteStates(c, &info) == fmi2OK && !info.newDiscreteStatesNeeded
             && api.EnterContinuousTimeMode(c) == fmi2OK;
    if (!ok) {
        api.common.FreeInstance(c);
        return NULL;
    }
    return c;
}

/* STEPS explicit Euler steps of H; the final states into x. */
static int integrate(fmi2Component c, fmi2Real x[NX])
{
    fmi2Real dx[NX];
    if (api.GetContinuousStates(c, x, NX) != fmi2OK) {
        return -1;
    }
    for (int k = 0; k < STEPS; k++) {
        if (api.SetTime(c, k * H) != fmi2OK || api.SetContinuousStates(c, x, NX) != fmi2OK
            || api.GetDerivatives(c, dx, NX) != fmi2OK) {
            return -1;
        }
        for (int i = 0; i < NX; i++) {
            x[i] += H * dx[i];
        }
        fmi2Boolean event = fmi2True, terminate = fmi2True;
        if (api.CompletedIntegratorStep(c, fmi2True, &event, &terminate) != fmi2OK || event
            || terminate) {
            return -1;
        }
    }
    return 0;
}

static void lifecycle(int k)
{
    fmi2Component c = start("lifecycle", 1 + k % 4, 1e-3);
    check(c != NULL, "instantiate and initialize as Model Exchange");
    if (!c) {
        return;
    }
    fmi2Real x[NX], nominal[NX];
    check(api.GetNominalsOfContinuousStates(c, nominal, NX) == fmi2OK && nominal[0] > 0.0,
          "nominals");
    check(api.GetEventIndicators(c, NULL, 0) == fmi2OK, "no event indicators");
    check(integrate(c, x) == 0 && x[1] > 0.0, "Euler steps under a positive torque");
    fmi2ValueReference unknown = VR_DER_THETA_DOT, known = VR_U;
    fmi2Real one = 1.0, d = 0.0;
    check(api.common.GetDirectionalDerivative(c, &unknown, 1, &known, 1, &one, &d) == fmi2OK
          && d > 0.0, "d theta_ddot / d u > 0");
    check(api.SetContinuousStates(c, x, NX - 1) == fmi2Error, "nx - 1 refused");
    check(api.SetTime(c, 0.0) == fmi2Error, "the error state refuses fmi2SetTime");
    check(api.common.Reset(c) == fmi2OK, "reset");
    fmi2EventInfo info;
    check(api.common.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK
          && api.common.EnterInitializationMode(c) == fmi2OK
          && api.common.ExitInitializationMode(c) == fmi2OK
          && api.NewDiscreteStates(c, &info) == fmi2OK && api.EnterEventMode(c) == fmi2OK
          && api.common.Terminate(c) == fmi2OK, "initialize again and terminate");
    api.common.FreeInstance(c);
}

typedef struct {
    int index;
    fmi2Real x[NX];
    int status;
} Job;

static void *run_job(void *argument)
{
    Job *job = argument;
    fmi2Component c = start("thread", 1 + job->index % 4, 1e-3 * (job->index + 1));
    job->status = c ? integrate(c, job->x) : -1;
    if (c) {
        api.common.FreeInstance(c);
    }
    return NULL;
}

int main(int argc, char **argv)
{
    if (argc != 3 || (strcmp(argv[1], "lifecycle") != 0 && strcmp(argv[1], "threads") != 0)) {
        fprintf(stderr, "usage: %s lifecycle|threads PLANT_SO\n", argv[0]);
        return 2;
    }
    if (load(argv[2]) != 0) {
        return 1;
    }
    if (strcmp(argv[1], "lifecycle") == 0) {
        for (int k = 0; k < LIFECYCLES; k++) {
            lifecycle(k);
        }
    } else {
        Job parallel[THREADS], sequential[THREADS];
        pthread_t threads[THREADS];
        for (int i = 0; i < THREADS; i++) {
            parallel[i].index = sequential[i].index = i;
            check(pthread_create(&threads[i], NULL, run_job, &parallel[i]) == 0, "thread");
        }
        for (int i = 0; i < THREADS; i++) {
            pthread_join(threads[i], NULL);
            run_job(&sequential[i]);
            check(parallel[i].status == 0 && sequential[i].status == 0, "integration");
            check(memcmp(parallel[i].x, sequential[i].x, sizeof parallel[i].x) == 0,
                  "threaded == sequential, bit for bit");
        }
    }
    fmi2_api_unload(&api.common);
    printf("model_exchange %s: %s (%d failed expectations)\n", argv[1],
           failures == 0 ? "passed" : "FAILED", failures);
    return failures == 0 ? 0 : 1;
}
