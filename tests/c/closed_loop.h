/* A Gauss-Seidel co-simulation of FlexibleLink and FuzzyTSMC through the
 * official C API: plant step, plant outputs to controller inputs,
 * controller step, controller u to plant u. Shared by cosim_check (one run)
 * and threads (many concurrent runs compared with sequential ones). */

#ifndef CLOSED_LOOP_H
#define CLOSED_LOOP_H

#include <stdint.h>
#include "fmi2_api.h"

typedef struct {
    const Fmi2Api *plant;
    const Fmi2Api *controller;
    const char *plant_guid;
    const char *controller_guid;
    const char *name;           /* instance-name prefix, e.g. "thread-3" */
    fmi2Real theta_start;       /* plant parameter theta_start (rad) */
    fmi2Real bump_amplitude;    /* controller parameter bump.amplitude (rad) */
    fmi2Real bump_start;        /* controller parameter bump.start (s) */
    fmi2Real bump_duration;     /* controller parameter bump.duration (s) */
    fmi2Real step;              /* communication step h (s) */
    unsigned long steps;        /* number of communication steps */
} LoopConfig;

typedef struct {
    int ok;                     /* 1 when every call returned fmi2OK */
    char failure[256];          /* the first failing call otherwise */
    unsigned long steps_done;
    fmi2Real theta;             /* plant theta at the end */
    fmi2Real theta_d;           /* controller theta_d at the end */
    fmi2Real u;                 /* controller u at the end */
    fmi2Real max_abs_u;
    uint64_t trajectory_hash;   /* FNV-1a over the bytes of every exchanged value */
} LoopResult;

/* Runs the loop; instances are always freed. Returns result->ok. */
int closed_loop_run(const LoopConfig *config, LoopResult *result);

#endif /* CLOSED_LOOP_H */
