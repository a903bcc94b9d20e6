/* No global mutable state (canBeInstantiatedOnlyOncePerProcess="false"):
 * THREADS threads each co-simulate their own FlexibleLink/FuzzyTSMC pair,
 * all started together by a barrier, with parameters that differ per
 * thread. Every concurrent run must equal, bitwise, the same configuration
 * run alone on the main thread: final values and a hash over every value
 * exchanged at every communication point. ROUNDS repetitions give the
 * scheduler several chances to interleave the calls.
 *
 * Usage: threads PLANT_SO CONTROLLER_SO */

#define _POSIX_C_SOURCE 200809L

#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "closed_loop.h"

#define THREADS 8
#define ROUNDS 3

typedef struct {
    LoopConfig config;
    LoopResult result;
    char name[32];
    pthread_barrier_t *start;
} Job;

static void *run_job(void *arg)
{
    Job *job = arg;
    pthread_barrier_wait(job->start);
    closed_loop_run(&job->config, &job->result);
    return NULL;
}

static int same_result(const LoopResult *a, const LoopResult *b)
{
    return a->ok == b->ok && a->steps_done == b->steps_done
        && memcmp(&a->theta, &b->theta, sizeof a->theta) == 0
        && memcmp(&a->theta_d, &b->theta_d, sizeof a->theta_d) == 0
        && memcmp(&a->u, &b->u, sizeof a->u) == 0
        && a->trajectory_hash == b->trajectory_hash;
}

int main(int argc, char **argv)
{
    Fmi2Api plant, controller;
    Job jobs[THREADS];
    LoopResult alone[THREADS];
    pthread_t threads[THREADS];
    pthread_barrier_t start;
    int failures = 0;
    int i, j, round;

    if (argc != 3) {
        fprintf(stderr, "usage: %s PLANT_SO CONTROLLER_SO\n", argv[0]);
        return 2;
    }
    if (fmi2_api_load(argv[1], &plant) != 0 || fmi2_api_load(argv[2], &controller) != 0) {
        return 1;
    }
    for (i = 0; i < THREADS; i++) {
        LoopConfig *c = &jobs[i].config;
        snprintf(jobs[i].name, sizeof jobs[i].name, "thread-%d", i);
        c->plant = &plant;
        c->controller = &controller;
        c->plant_guid = PLANT_GUID;
        c->controller_guid = CONTROLLER_GUID;
        c->name = jobs[i].name;
        c->theta_start = 0.005 * i;           /* differs per thread */
        c->bump_amplitude = 0.05 + 0.02 * i;  /* differs per thread */
        c->bump_start = 0.0;
        c->bump_duration = 2.0;
        c->step = 1e-4;
        c->steps = 5000;                      /* 0.5 s */
        jobs[i].start = &start;
        /* The reference: this configuration alone, on the main thread. */
        if (!closed_loop_run(c, &alone[i])) {
            printf("FAIL: %s alone: %s\n", c->name, alone[i].failure);
            failures++;
        }
    }
    /* The configurations really differ, so equal results below are not an
     * artefact of identical inputs. */
    for (i = 0; i < THREADS; i++) {
        for (j = i + 1; j < THREADS; j++) {
            if (alone[i].trajectory_hash == alone[j].trajectory_hash) {
                printf("FAIL: threads %d and %d have the same trajectory alone\n", i, j);
                failures++;
            }
        }
    }
    for (round = 0; round < ROUNDS && failures == 0; round++) {
        pthread_barrier_init(&start, NULL, THREADS);
        for (i = 0; i < THREADS; i++) {
            if (pthread_create(&threads[i], NULL, run_job, &jobs[i]) != 0) {
                printf("FAIL: pthread_create\n");
                return 1;
            }
        }
        for (i = 0; i < THREADS; i++) {
            pthread_join(threads[i], NULL);
        }
        pthread_barrier_destroy(&start);
        for (i = 0; i < THREADS; i++) {
            if (!jobs[i].result.ok) {
                printf("FAIL: round %d, %s: %s\n", round, jobs[i].name, jobs[i].result.failure);
                failures++;
            } else if (!same_result(&jobs[i].result, &alone[i])) {
                printf("FAIL: round %d, %s: concurrent result differs from the run alone"
                       " (theta %.17g vs %.17g)\n",
                       round, jobs[i].name, jobs[i].result.theta, alone[i].theta);
                failures++;
            }
        }
    }
    fmi2_api_unload(&plant);
    fmi2_api_unload(&controller);
    printf("threads: %d threads x %d rounds, %s\n", THREADS, ROUNDS,
           failures == 0 ? "all bitwise equal to the sequential runs" : "FAILED");
    return failures == 0 ? 0 : 1;
}
