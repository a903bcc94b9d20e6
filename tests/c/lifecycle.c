/* Memory check of the whole instance lifecycle, meant to run under
 * valgrind memcheck (c.mk: --error-exitcode=1 --leak-check=full
 * --errors-for-leak-kinds=definite). For each FMU, LIFECYCLES times:
 * instantiate (and a refused instantiation with a wrong GUID), set
 * parameters, initialize, step, get/set/serialize/deserialize FMU states,
 * provoke an fmi2Error with a truncated serialized state, reset,
 * initialize and step again, terminate and free; then a second instance
 * that is freed while it still holds three FMU states (two from
 * fmi2GetFMUstate, one from fmi2DeSerializeFMUstate): the instance owns
 * its states and must free them with itself; and, once per FMU, instances
 * that their logger frees from inside its callback. Valgrind proves the
 * absence of invalid accesses and definite leaks on all of these paths,
 * including the error paths; the status and value checks below prove the
 * calls did what they should (exit status 1 otherwise).
 *
 * Usage: lifecycle PLANT_SO CONTROLLER_SO */

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_api.h"

#define LIFECYCLES 1000
#define STEP 1e-4

/* What the lifecycle needs to know about one FMU (value references from
 * the files in modelDescription/). */
typedef struct {
    const char *name;
    const char *guid;
    fmi2ValueReference real_parameter;
    fmi2Real real_parameter_value;
    fmi2ValueReference integer_parameter;
    fmi2Integer integer_parameter_value;
    fmi2ValueReference input;
    fmi2Real input_value;
    fmi2ValueReference output;
} FmuCase;

static const FmuCase PLANT = {
    "FlexibleLink", PLANT_GUID,
    8, 0.02,    /* theta_start */
    0, 2,       /* n_modes */
    100, 1e-3,  /* u */
    200         /* theta */
};
static const FmuCase CONTROLLER = {
    "FuzzyTSMC", CONTROLLER_GUID,
    25, 0.1,    /* bump.amplitude */
    24, 1,      /* trajectory: windowed sine */
    100, 0.01,  /* theta (measured) */
    200         /* u */
};

typedef struct {
    unsigned long messages;
} LogCount;

/* Counts instead of printing: 1000 lifecycles with provoked errors would
 * flood the output. Still formats every message, so format/argument
 * mismatches in the FMU show up under valgrind. */
static void counting_logger(fmi2ComponentEnvironment env, fmi2String instance,
                            fmi2Status status, fmi2String category,
                            fmi2String message, ...)
{
    char text[512];
    va_list args;
    LogCount *count = env;
    (void)instance;
    (void)status;
    (void)category;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    count->messages++;
}

static int failures;

/* Records a failed expectation; returns whether it held. */
static int expect(int condition, const FmuCase *fmu, int lifecycle, const char *what)
{
    if (!condition) {
        failures++;
        if (failures <= 20) {
            printf("FAIL: %s lifecycle %d: %s\n", fmu->name, lifecycle, what);
        }
    }
    return condition;
}

#define EXPECT_OK(call, what) expect((call) == fmi2OK, fmu, lifecycle, what)

static int initialize(const Fmi2Api *api, fmi2Component c, const FmuCase *fmu, int lifecycle)
{
    return EXPECT_OK(api->SetReal(c, &fmu->real_parameter, 1, &fmu->real_parameter_value),
                     "fmi2SetReal(parameter)")
        && EXPECT_OK(api->SetInteger(c, &fmu->integer_parameter, 1,
                                     &fmu->integer_parameter_value),
                     "fmi2SetInteger(parameter)")
        && EXPECT_OK(api->SetupExperiment(c, fmi2True, 1e-6, 0.0, fmi2False, 0.0),
                     "fmi2SetupExperiment")
        && EXPECT_OK(api->EnterInitializationMode(c), "fmi2EnterInitializationMode")
        && EXPECT_OK(api->SetReal(c, &fmu->input, 1, &fmu->input_value), "fmi2SetReal(input)")
        && EXPECT_OK(api->ExitInitializationMode(c), "fmi2ExitInitializationMode");
}

/* Steps from communication point `from` (in steps of STEP) over `count`
 * steps and reads the output after the last one into *output. */
static int steps(const Fmi2Api *api, fmi2Component c, const FmuCase *fmu, int lifecycle,
                 int from, int count, fmi2Real *output)
{
    int k;
    for (k = from; k < from + count; k++) {
        if (!EXPECT_OK(api->DoStep(c, k * STEP, STEP, fmi2False), "fmi2DoStep")) {
            return 0;
        }
    }
    return EXPECT_OK(api->GetReal(c, &fmu->output, 1, output), "fmi2GetReal(output)");
}

/* FMU states: saved at step 3, restored directly and through a serialized
 * copy; both replays of steps 3..5 must give the same output bitwise. */
static int states(const Fmi2Api *api, fmi2Component c, const FmuCase *fmu, int lifecycle)
{
    fmi2FMUstate saved = NULL;
    fmi2FMUstate restored = NULL;
    fmi2FMUstate truncated = NULL;
    fmi2Byte *bytes = NULL;
    size_t size = 0;
    fmi2Real first = 0.0, again = 0.0, deserialized = 0.0;
    int good = EXPECT_OK(api->GetFMUstate(c, &saved), "fmi2GetFMUstate(NULL)")
        && steps(api, c, fmu, lifecycle, 3, 2, &first)
        && EXPECT_OK(api->SetFMUstate(c, saved), "fmi2SetFMUstate")
        && steps(api, c, fmu, lifecycle, 3, 2, &again)
        && expect(memcmp(&first, &again, sizeof first) == 0, fmu, lifecycle,
                  "replay after fmi2SetFMUstate differs")
        /* A second Get into the same state reuses it (state at step 5). */
        && EXPECT_OK(api->GetFMUstate(c, &saved), "fmi2GetFMUstate(existing)")
        && EXPECT_OK(api->SerializedFMUstateSize(c, saved, &size), "fmi2SerializedFMUstateSize")
        && expect(size > 0 && (bytes = malloc(size)) != NULL, fmu, lifecycle, "state size")
        && EXPECT_OK(api->SerializeFMUstate(c, saved, bytes, size), "fmi2SerializeFMUstate")
        && EXPECT_OK(api->DeSerializeFMUstate(c, bytes, size, &restored),
                     "fmi2DeSerializeFMUstate")
        && steps(api, c, fmu, lifecycle, 5, 2, &first)
        && EXPECT_OK(api->SetFMUstate(c, restored), "fmi2SetFMUstate(deserialized)")
        && steps(api, c, fmu, lifecycle, 5, 2, &deserialized)
        && expect(memcmp(&first, &deserialized, sizeof first) == 0, fmu, lifecycle,
                  "replay after deserialization differs");
    if (saved != NULL) {
        good &= EXPECT_OK(api->FreeFMUstate(c, &saved), "fmi2FreeFMUstate");
        good &= expect(saved == NULL, fmu, lifecycle, "fmi2FreeFMUstate leaves the pointer");
    }
    if (restored != NULL) {
        good &= EXPECT_OK(api->FreeFMUstate(c, &restored), "fmi2FreeFMUstate(deserialized)");
    }
    /* A truncated buffer is refused with fmi2Error (the error path must not
     * leak either); Reset is one of the calls allowed after it. */
    if (good) {
        good = expect(api->DeSerializeFMUstate(c, bytes, size - 1, &truncated) == fmi2Error,
                      fmu, lifecycle, "truncated serialized state not refused with fmi2Error")
            && expect(truncated == NULL, fmu, lifecycle,
                      "refused deserialization returned a state");
    }
    free(bytes);
    return good;
}

/* An instance freed while it holds FMU states: fmi2FreeInstance frees
 * them (valgrind: no definite leak). */
static void kept_states(const Fmi2Api *api, const FmuCase *fmu, int lifecycle,
                        const fmi2CallbackFunctions *callbacks)
{
    fmi2FMUstate first = NULL, second = NULL, deserialized = NULL;
    fmi2Byte *bytes = NULL;
    size_t size = 0;
    fmi2Real output = 0.0;
    fmi2Component c = api->Instantiate("kept-states", fmi2CoSimulation, fmu->guid, NULL,
                                       callbacks, fmi2False, fmi2False);
    if (!expect(c != NULL, fmu, lifecycle, "fmi2Instantiate (kept states) returned NULL")) {
        return;
    }
    if (initialize(api, c, fmu, lifecycle)
        && EXPECT_OK(api->GetFMUstate(c, &first), "fmi2GetFMUstate(kept, first)")
        && steps(api, c, fmu, lifecycle, 0, 2, &output)
        && EXPECT_OK(api->GetFMUstate(c, &second), "fmi2GetFMUstate(kept, second)")
        && expect(first != second, fmu, lifecycle, "two fmi2GetFMUstate(NULL) gave one state")
        && EXPECT_OK(api->SerializedFMUstateSize(c, second, &size),
                     "fmi2SerializedFMUstateSize(kept)")
        && expect(size > 0 && (bytes = malloc(size)) != NULL, fmu, lifecycle, "kept state size")
        && EXPECT_OK(api->SerializeFMUstate(c, second, bytes, size), "fmi2SerializeFMUstate(kept)")
        && EXPECT_OK(api->DeSerializeFMUstate(c, bytes, size, &deserialized),
                     "fmi2DeSerializeFMUstate(kept)")) {
        expect(deserialized != NULL, fmu, lifecycle, "fmi2DeSerializeFMUstate gave no state");
    }
    free(bytes);
    /* No fmi2FreeFMUstate: the three states go with the instance. */
    api->FreeInstance(c);
}

static void lifecycle_once(const Fmi2Api *api, const FmuCase *fmu, int lifecycle,
                           const fmi2CallbackFunctions *callbacks)
{
    fmi2Real output = 0.0, before_reset = 0.0;
    fmi2Component c;

    /* A wrong GUID is refused (NULL), every tenth time to keep it cheap. */
    if (lifecycle % 10 == 0) {
        c = api->Instantiate("wrong-guid", fmi2CoSimulation, "{not-the-guid}", NULL,
                             callbacks, fmi2False, fmi2False);
        expect(c == NULL, fmu, lifecycle, "fmi2Instantiate accepted a wrong GUID");
        if (c != NULL) {
            api->FreeInstance(c);
        }
    }
    c = api->Instantiate("lifecycle", fmi2CoSimulation, fmu->guid, NULL, callbacks,
                         fmi2False, fmi2False);
    if (!expect(c != NULL, fmu, lifecycle, "fmi2Instantiate returned NULL")) {
        return;
    }
    if (initialize(api, c, fmu, lifecycle)
        && steps(api, c, fmu, lifecycle, 0, 7, &before_reset)
        && EXPECT_OK(api->Reset(c), "fmi2Reset")
        && initialize(api, c, fmu, lifecycle)
        && steps(api, c, fmu, lifecycle, 0, 3, &output)
        && states(api, c, fmu, lifecycle)
        && EXPECT_OK(api->Reset(c), "fmi2Reset after fmi2Error")
        && initialize(api, c, fmu, lifecycle)
        && steps(api, c, fmu, lifecycle, 0, 7, &output)) {
        /* Reset returned to the start values: the same seven steps. */
        expect(memcmp(&output, &before_reset, sizeof output) == 0, fmu, lifecycle,
               "the run after fmi2Reset differs from the first run");
        EXPECT_OK(api->Terminate(c), "fmi2Terminate");
    }
    api->FreeInstance(c);
    kept_states(api, fmu, lifecycle, callbacks);
}

/* A logger that calls back into the FMU: it frees the instance it is told
 * about, once, from inside the callback. */
typedef struct {
    const Fmi2Api *api;
    fmi2Component component;
    int frees;
} Reentry;

static void freeing_logger(fmi2ComponentEnvironment env, fmi2String instance,
                           fmi2Status status, fmi2String category,
                           fmi2String message, ...)
{
    Reentry *reentry = env;
    (void)instance;
    (void)status;
    (void)category;
    (void)message;
    if (reentry->component != NULL && reentry->frees == 0) {
        reentry->frees++;
        reentry->api->FreeInstance(reentry->component);
    }
}

/* Instances freed by their own logger (valgrind: no invalid access, no
 * double free): during fmi2FreeInstance's message about the FMU state it
 * still holds (the re-entrant fmi2FreeInstance finds no instance any more),
 * and during the message of a refused call (fmi2DoStep before
 * initialization), which returns fmi2Error. */
static void freed_by_its_logger(const Fmi2Api *api, const FmuCase *fmu)
{
    Reentry reentry = {api, NULL, 0};
    const fmi2CallbackFunctions callbacks = {freeing_logger, calloc, free, NULL, &reentry};
    fmi2FMUstate state = NULL;
    fmi2Component c = api->Instantiate("reentry", fmi2CoSimulation, fmu->guid, NULL,
                                       &callbacks, fmi2False, fmi2True);
    int lifecycle = -1;

    if (!expect(c != NULL, fmu, lifecycle, "fmi2Instantiate (reentry) returned NULL")) {
        return;
    }
    if (initialize(api, c, fmu, lifecycle)
        && EXPECT_OK(api->GetFMUstate(c, &state), "fmi2GetFMUstate(reentry)")) {
        reentry.component = c;
        api->FreeInstance(c);
        expect(reentry.frees == 1, fmu, lifecycle,
               "fmi2FreeInstance with a state held did not call the logger");
    } else {
        api->FreeInstance(c);
    }
    reentry.component = NULL;
    reentry.frees = 0;
    c = api->Instantiate("reentry", fmi2CoSimulation, fmu->guid, NULL, &callbacks, fmi2False,
                         fmi2True);
    if (!expect(c != NULL, fmu, lifecycle, "fmi2Instantiate (reentry) returned NULL")) {
        return;
    }
    reentry.component = c;
    expect(api->DoStep(c, 0.0, STEP, fmi2False) == fmi2Error && reentry.frees == 1, fmu,
           lifecycle, "fmi2DoStep before initialization, freed by its logger");
}

static void run(const char *library, const FmuCase *fmu)
{
    Fmi2Api api;
    LogCount count = {0};
    const fmi2CallbackFunctions callbacks = {counting_logger, calloc, free, NULL, &count};
    int i;

    if (fmi2_api_load(library, &api) != 0) {
        failures++;
        return;
    }
    for (i = 0; i < LIFECYCLES; i++) {
        lifecycle_once(&api, fmu, i, &callbacks);
    }
    freed_by_its_logger(&api, fmu);
    /* Freeing nothing does nothing (FMI 2.0: NULL arguments are ignored). */
    api.FreeInstance(NULL);
    printf("%s: %d lifecycles, %lu log messages\n", fmu->name, LIFECYCLES, count.messages);
    fmi2_api_unload(&api);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s PLANT_SO CONTROLLER_SO\n", argv[0]);
        return 2;
    }
    run(argv[1], &PLANT);
    run(argv[2], &CONTROLLER);
    printf("lifecycle: %s (%d failed expectations)\n", failures == 0 ? "passed" : "FAILED",
           failures);
    return failures == 0 ? 0 : 1;
}
