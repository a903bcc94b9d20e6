/* See closed_loop.h. Every FMI call's status is checked: anything other
 * than fmi2OK ends the run with a message naming the call. */

#include "closed_loop.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Value references from modelDescription/FlexibleLink.xml. */
enum {
    PLANT_THETA_START = 8,
    PLANT_U = 100,
    PLANT_FIRST_OUTPUT = 200 /* theta, theta_dot, q[1..4], q_dot[1..4], w_tip */
};
/* Value references from modelDescription/FuzzyTSMC.xml. */
enum {
    CTRL_BUMP_AMPLITUDE = 25,
    CTRL_BUMP_START = 26,
    CTRL_BUMP_DURATION = 27,
    CTRL_FIRST_INPUT = 100, /* theta, theta_dot, q[1..4], q_dot[1..4], w_tip */
    CTRL_U = 200,
    CTRL_THETA_D = 201
};
#define N_MEASURED 11

typedef struct {
    LoopResult *result;
    fmi2Component plant;
    fmi2Component controller;
    fmi2ValueReference plant_outputs[N_MEASURED];
    fmi2ValueReference controller_inputs[N_MEASURED];
    fmi2Real measured[N_MEASURED];
    fmi2Real u;
} Loop;

static void hash_bytes(uint64_t *hash, const void *data, size_t size)
{
    const unsigned char *bytes = data;
    size_t i;
    for (i = 0; i < size; i++) {
        *hash ^= bytes[i];
        *hash *= UINT64_C(0x100000001b3);
    }
}

/* Records a failing status; returns 1 when the call succeeded. */
static int ok(Loop *loop, fmi2Status status, const char *call, unsigned long step)
{
    if (status == fmi2OK) {
        return 1;
    }
    if (loop->result->ok) {
        loop->result->ok = 0;
        snprintf(loop->result->failure, sizeof loop->result->failure,
                 "%s returned %s at communication step %lu", call,
                 fmi2_status_name(status), step);
    }
    return 0;
}

/* Plant outputs -> controller inputs; hashed. */
static int exchange_measurements(Loop *loop, const LoopConfig *c, unsigned long k)
{
    if (!ok(loop, c->plant->GetReal(loop->plant, loop->plant_outputs, N_MEASURED,
                                    loop->measured), "plant fmi2GetReal(outputs)", k)) {
        return 0;
    }
    hash_bytes(&loop->result->trajectory_hash, loop->measured, sizeof loop->measured);
    return ok(loop, c->controller->SetReal(loop->controller, loop->controller_inputs,
                                           N_MEASURED, loop->measured),
              "controller fmi2SetReal(inputs)", k);
}

/* Controller u -> plant u; hashed. */
static int exchange_torque(Loop *loop, const LoopConfig *c, unsigned long k)
{
    const fmi2ValueReference ctrl_u = CTRL_U;
    const fmi2ValueReference plant_u = PLANT_U;
    if (!ok(loop, c->controller->GetReal(loop->controller, &ctrl_u, 1, &loop->u),
            "controller fmi2GetReal(u)", k)) {
        return 0;
    }
    hash_bytes(&loop->result->trajectory_hash, &loop->u, sizeof loop->u);
    if (fabs(loop->u) > loop->result->max_abs_u) {
        loop->result->max_abs_u = fabs(loop->u);
    }
    return ok(loop, c->plant->SetReal(loop->plant, &plant_u, 1, &loop->u),
              "plant fmi2SetReal(u)", k);
}

static int set_parameters(Loop *loop, const LoopConfig *c)
{
    const fmi2ValueReference plant_vr = PLANT_THETA_START;
    const fmi2ValueReference ctrl_vr[3] = {CTRL_BUMP_AMPLITUDE, CTRL_BUMP_START,
                                           CTRL_BUMP_DURATION};
    const fmi2Real ctrl_values[3] = {c->bump_amplitude, c->bump_start, c->bump_duration};
    return ok(loop, c->plant->SetReal(loop->plant, &plant_vr, 1, &c->theta_start),
              "plant fmi2SetReal(theta_start)", 0)
        && ok(loop, c->controller->SetReal(loop->controller, ctrl_vr, 3, ctrl_values),
              "controller fmi2SetReal(bump)", 0);
}

static int initialize(Loop *loop, const LoopConfig *c)
{
    const fmi2Real stop = (fmi2Real)c->steps * c->step;
    /* Both declare the stop time, so the last step must end at it within the
     * FMUs' tolerance although k h is not bitwise equal to the sum. */
    return ok(loop, c->plant->SetupExperiment(loop->plant, fmi2False, 0.0, 0.0, fmi2True, stop),
              "plant fmi2SetupExperiment", 0)
        && ok(loop, c->controller->SetupExperiment(loop->controller, fmi2False, 0.0, 0.0,
                                                   fmi2True, stop),
              "controller fmi2SetupExperiment", 0)
        && ok(loop, c->plant->EnterInitializationMode(loop->plant),
              "plant fmi2EnterInitializationMode", 0)
        && ok(loop, c->controller->EnterInitializationMode(loop->controller),
              "controller fmi2EnterInitializationMode", 0)
        /* Initial exchange along the InitialUnknowns: measurements, then u. */
        && exchange_measurements(loop, c, 0)
        && exchange_torque(loop, c, 0)
        && ok(loop, c->plant->ExitInitializationMode(loop->plant),
              "plant fmi2ExitInitializationMode", 0)
        && ok(loop, c->controller->ExitInitializationMode(loop->controller),
              "controller fmi2ExitInitializationMode", 0);
}

static int advance(Loop *loop, const LoopConfig *c)
{
    unsigned long k;
    for (k = 0; k < c->steps; k++) {
        const fmi2Real tc = (fmi2Real)k * c->step; /* t0 + k h, not a running sum */
        if (!ok(loop, c->plant->DoStep(loop->plant, tc, c->step, fmi2True),
                "plant fmi2DoStep", k)
            || !exchange_measurements(loop, c, k)
            || !ok(loop, c->controller->DoStep(loop->controller, tc, c->step, fmi2True),
                   "controller fmi2DoStep", k)
            || !exchange_torque(loop, c, k)) {
            return 0;
        }
        loop->result->steps_done = k + 1;
    }
    return 1;
}

static int read_final(Loop *loop, const LoopConfig *c, unsigned long k)
{
    const fmi2ValueReference theta_d = CTRL_THETA_D;
    loop->result->theta = loop->measured[0];
    loop->result->u = loop->u;
    return ok(loop, c->controller->GetReal(loop->controller, &theta_d, 1,
                                           &loop->result->theta_d),
              "controller fmi2GetReal(theta_d)", k)
        && ok(loop, c->plant->Terminate(loop->plant), "plant fmi2Terminate", k)
        && ok(loop, c->controller->Terminate(loop->controller), "controller fmi2Terminate", k);
}

int closed_loop_run(const LoopConfig *c, LoopResult *result)
{
    char plant_name[128];
    char controller_name[128];
    const fmi2CallbackFunctions callbacks = {fmi2_print_logger, calloc, free, NULL, NULL};
    Loop loop;
    int i;

    memset(result, 0, sizeof *result);
    result->ok = 1;
    result->trajectory_hash = UINT64_C(0xcbf29ce484222325);
    memset(&loop, 0, sizeof loop);
    loop.result = result;
    for (i = 0; i < N_MEASURED; i++) {
        loop.plant_outputs[i] = (fmi2ValueReference)(PLANT_FIRST_OUTPUT + i);
        loop.controller_inputs[i] = (fmi2ValueReference)(CTRL_FIRST_INPUT + i);
    }
    snprintf(plant_name, sizeof plant_name, "%s-plant", c->name);
    snprintf(controller_name, sizeof controller_name, "%s-controller", c->name);

    /* No resources are used: the resource location is NULL. */
    loop.plant = c->plant->Instantiate(plant_name, fmi2CoSimulation, c->plant_guid, NULL,
                                       &callbacks, fmi2False, fmi2False);
    loop.controller = c->controller->Instantiate(controller_name, fmi2CoSimulation,
                                                 c->controller_guid, NULL, &callbacks,
                                                 fmi2False, fmi2False);
    if (loop.plant == NULL || loop.controller == NULL) {
        result->ok = 0;
        snprintf(result->failure, sizeof result->failure,
                 "fmi2Instantiate returned NULL (plant %p, controller %p)",
                 (void *)loop.plant, (void *)loop.controller);
    } else if (set_parameters(&loop, c) && initialize(&loop, c) && advance(&loop, c)) {
        read_final(&loop, c, c->steps);
    }
    /* After an error only FreeInstance follows (never Terminate). */
    if (loop.plant != NULL) {
        c->plant->FreeInstance(loop.plant);
    }
    if (loop.controller != NULL) {
        c->controller->FreeInstance(loop.controller);
    }
    return result->ok;
}
