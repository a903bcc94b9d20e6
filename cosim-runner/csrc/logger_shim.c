/*
 * Variadic FMI 2.0 logger callback for the cosim-runner importer.
 *
 * Stable Rust cannot define a C-variadic function, so this shim receives the
 * printf-style call from the FMU, formats it with vsnprintf and forwards the
 * finished text to a Rust function.  The Rust function is not linked by name:
 * the component environment handed to the FMU points to a struct whose first
 * member is that function pointer, so no global state or exported Rust symbol
 * is involved.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*cosim_log_deliver)(void *env, const char *instance_name, int status,
                                  const char *category, const char *message);

/* Layout of the first member of the Rust `LogEnv` (#[repr(C)]). */
typedef struct {
    cosim_log_deliver deliver;
} cosim_log_env;

#define COSIM_LOG_STACK_BUFFER 1024

void cosim_fmi2_logger(void *env, const char *instance_name, int status,
                       const char *category, const char *message, ...) {
    cosim_log_env *target = (cosim_log_env *)env;
    char stack_buffer[COSIM_LOG_STACK_BUFFER];
    char *text = stack_buffer;
    char *heap_buffer = NULL;
    va_list args;
    int needed;

    if (target == NULL || target->deliver == NULL) {
        return;
    }
    if (message == NULL) {
        target->deliver(env, instance_name, status, category, "");
        return;
    }

    va_start(args, message);
    needed = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);

    if (needed < 0) {
        /* Formatting failed: hand over the raw format string as plain data. */
        text = (char *)message;
    } else if ((size_t)needed >= sizeof stack_buffer) {
        heap_buffer = (char *)malloc((size_t)needed + 1);
        if (heap_buffer != NULL) {
            va_start(args, message);
            vsnprintf(heap_buffer, (size_t)needed + 1, message, args);
            va_end(args);
            text = heap_buffer;
        }
        /* Without memory the truncated stack copy is delivered. */
    }

    target->deliver(env, instance_name, status, category, text);
    free(heap_buffer);
}
