/* Interoperability with the official FMI 2.0 headers: loads FlexibleLink and
 * FuzzyTSMC with dlopen, stores all 34 symbols in pointers of the official
 * function types (fmi2_api.c) and runs a 1 s Gauss-Seidel co-simulation at
 * h = 1e-4 s through them; then passes each FMU's components and FMU states
 * to the other library's functions, which must refuse them. Exit status 0
 * only when every check passes.
 *
 * Usage: cosim_check PLANT_SO CONTROLLER_SO
 * PLANT_GUID and CONTROLLER_GUID are defined by c.mk from the guid
 * attributes of the XML files in modelDescription/. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "closed_loop.h"

#ifndef PLANT_GUID
#error "PLANT_GUID must be defined (the guid of modelDescription/FlexibleLink.xml)"
#endif
#ifndef CONTROLLER_GUID
#error "CONTROLLER_GUID must be defined (the guid of modelDescription/FuzzyTSMC.xml)"
#endif

/* The bump reference (64 A g^3, g = tau (1 - tau), tau = t / 2 s) starts at
 * 0 and peaks at its amplitude at 1 s: the hub, started 0.01 rad off, must
 * track it. */
#define BUMP_AMPLITUDE 0.15
#define FINAL_TOLERANCE 1e-5

static int passed;
static int failed;

static void check(int condition, const char *what)
{
    printf("%s: %s\n", condition ? "PASS" : "FAIL", what);
    if (condition) {
        passed++;
    } else {
        failed++;
    }
}

/* The version functions answer what the FMI 2.0 standard fixes. */
static void check_versions(const Fmi2Api *api, const char *which)
{
    char what[128];
    const char *version = api->GetVersion();
    const char *platform = api->GetTypesPlatform();
    snprintf(what, sizeof what, "%s: fmi2GetVersion is \"2.0\", fmi2GetTypesPlatform \"default\"",
             which);
    check(version != NULL && strcmp(version, "2.0") == 0
              && platform != NULL && strcmp(platform, fmi2TypesPlatform) == 0,
          what);
}

static void check_closed_loop(const Fmi2Api *plant, const Fmi2Api *controller)
{
    const LoopConfig config = {
        plant, controller, PLANT_GUID, CONTROLLER_GUID, "cosim_check",
        0.01,           /* theta_start: an initial error to remove */
        BUMP_AMPLITUDE, 0.0, 2.0, /* amplitude, start, duration */
        1e-4, 10000     /* h = 1e-4 s, 1 s */
    };
    LoopResult result;
    char what[256];

    closed_loop_run(&config, &result);
    if (!result.ok) {
        printf("  %s\n", result.failure);
    }
    check(result.ok && result.steps_done == config.steps,
          "10000 communication steps, every call returned fmi2OK");
    printf("  theta(1 s) = %.9f rad, theta_d(1 s) = %.9f rad, u(1 s) = %.3e N.m,"
           " max |u| = %.3e N.m\n",
           result.theta, result.theta_d, result.u, result.max_abs_u);
    /* Proves the parameters set while instantiated reached the controller. */
    check(result.ok && fabs(result.theta_d - BUMP_AMPLITUDE) < 1e-9,
          "theta_d(1 s) is the bump's peak");
    snprintf(what, sizeof what, "|theta - theta_d| at 1 s below %g rad", FINAL_TOLERANCE);
    check(result.ok && isfinite(result.theta)
              && fabs(result.theta - result.theta_d) < FINAL_TOLERANCE,
          what);
}

/* A logger that only counts (the refusals below are expected). */
static unsigned long foreign_messages;
static void counting_logger(fmi2ComponentEnvironment env, fmi2String instance,
                            fmi2Status status, fmi2String category,
                            fmi2String message, ...)
{
    (void)env;
    (void)instance;
    (void)status;
    (void)category;
    (void)message;
    foreign_messages++;
}

static fmi2Component initialized(const Fmi2Api *api, const char *guid,
                                 const fmi2CallbackFunctions *callbacks)
{
    fmi2Component c = api->Instantiate("foreign", fmi2CoSimulation, guid, NULL,
                                       callbacks, fmi2False, fmi2False);
    if (c != NULL
        && (api->SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK
            || api->EnterInitializationMode(c) != fmi2OK
            || api->ExitInitializationMode(c) != fmi2OK)) {
        api->FreeInstance(c);
        return NULL;
    }
    return c;
}

/* Both FMUs are built on the same export layer: a component or an FMU state
 * of one, passed to the functions of the other library, is refused as a
 * foreign pointer (fmi2Error, nothing changed, fmi2FreeInstance does
 * nothing), and the instance stays usable by its own library. */
static void check_foreign_components(const Fmi2Api *plant, const Fmi2Api *controller)
{
    const fmi2CallbackFunctions callbacks = {counting_logger, calloc, free, NULL, NULL};
    const Fmi2Api *apis[2] = {plant, controller};
    const char *guids[2] = {PLANT_GUID, CONTROLLER_GUID};
    const char *names[2] = {"FlexibleLink", "FuzzyTSMC"};
    int own;

    for (own = 0; own < 2; own++) {
        const Fmi2Api *api = apis[own];
        const Fmi2Api *other_api = apis[1 - own];
        fmi2Component mine = initialized(api, guids[own], &callbacks);
        fmi2Component other = initialized(other_api, guids[1 - own], &callbacks);
        fmi2ValueReference output = 200;
        fmi2Real value = 0.0;
        fmi2FMUstate state = NULL;
        char what[256];

        snprintf(what, sizeof what, "%s and %s instantiated and initialized",
                 names[own], names[1 - own]);
        check(mine != NULL && other != NULL, what);
        if (mine == NULL || other == NULL) {
            if (mine != NULL) api->FreeInstance(mine);
            if (other != NULL) other_api->FreeInstance(other);
            continue;
        }
        snprintf(what, sizeof what,
                 "%s's fmi2DoStep, fmi2GetReal, fmi2Reset and fmi2Terminate refuse a %s component",
                 names[own], names[1 - own]);
        check(api->DoStep(other, 0.0, 1e-4, fmi2False) == fmi2Error
                  && api->GetReal(other, &output, 1, &value) == fmi2Error
                  && api->Reset(other) == fmi2Error
                  && api->Terminate(other) == fmi2Error,
              what);
        api->FreeInstance(other);
        snprintf(what, sizeof what,
                 "the %s instance, after %s's fmi2FreeInstance of it, steps on (not freed, not reset)",
                 names[1 - own], names[own]);
        check(other_api->DoStep(other, 0.0, 1e-4, fmi2False) == fmi2OK
                  && other_api->GetReal(other, &output, 1, &value) == fmi2OK,
              what);
        snprintf(what, sizeof what, "%s's fmi2SetFMUstate refuses a state of %s",
                 names[own], names[1 - own]);
        check(other_api->GetFMUstate(other, &state) == fmi2OK
                  && api->SetFMUstate(mine, state) == fmi2Error,
              what);
        other_api->FreeFMUstate(other, &state);
        other_api->FreeInstance(other);
        api->FreeInstance(mine);
    }
}

int main(int argc, char **argv)
{
    Fmi2Api plant;
    Fmi2Api controller;

    if (argc != 3) {
        fprintf(stderr, "usage: %s PLANT_SO CONTROLLER_SO\n", argv[0]);
        return 2;
    }
    check(fmi2_api_load(argv[1], &plant) == 0, "FlexibleLink exports all 34 functions");
    check(fmi2_api_load(argv[2], &controller) == 0, "FuzzyTSMC exports all 34 functions");
    if (failed == 0) {
        check_versions(&plant, "FlexibleLink");
        check_versions(&controller, "FuzzyTSMC");
        check_closed_loop(&plant, &controller);
        check_foreign_components(&plant, &controller);
        fmi2_api_unload(&plant);
        fmi2_api_unload(&controller);
    }
    printf("cosim_check: %d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
