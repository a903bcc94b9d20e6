/*
 * The variadic FMI 2.0 logger callback of this workspace, for the importer (cosim-runner) and
 * the conformance harness (fmi2-conformance) alike.
 *
 * Stable Rust cannot define a C-variadic function, so this shim receives the printf-style call
 * from the FMU, formats it with vsnprintf and forwards the format and the finished text to a
 * non-variadic Rust function. That function is not linked by name: the component environment
 * handed to the FMU points to a struct whose first member is its pointer (`fmi2_sys::LogTarget`),
 * so no global state or exported Rust symbol is involved.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmi2_sys_deliver)(void *env, const char *instance_name, int status,
                                 const char *category, const char *format, const char *message);

/* Layout of the first member of the environment (`fmi2_sys::LogTarget`, #[repr(C)]). */
typedef struct {
    fmi2_sys_deliver deliver;
} fmi2_sys_log_target;

#define FMI2_SYS_LOG_STACK_BUFFER 1024

void fmi2_sys_formatting_logger(void *env, const char *instance_name, int status,
                                const char *category, const char *format, ...) {
    fmi2_sys_log_target *target = (fmi2_sys_log_target *)env;
    char stack_buffer[FMI2_SYS_LOG_STACK_BUFFER];
    char *text = stack_buffer;
    char *heap_buffer = NULL;
    va_list args;
    int needed;

    if (target == NULL || target->deliver == NULL) {
        return;
    }
    if (format == NULL) {
        /* Nothing to format: both are handed over as missing. */
        target->deliver(env, instance_name, status, category, NULL, NULL);
        return;
    }

    va_start(args, format);
    needed = vsnprintf(stack_buffer, sizeof stack_buffer, format, args);
    va_end(args);

    if (needed < 0) {
        /* Formatting failed: hand over the raw format string as plain data. */
        text = (char *)format;
    } else if ((size_t)needed >= sizeof stack_buffer) {
        heap_buffer = (char *)malloc((size_t)needed + 1);
        if (heap_buffer != NULL) {
            va_start(args, format);
            vsnprintf(heap_buffer, (size_t)needed + 1, format, args);
            va_end(args);
            text = heap_buffer;
        }
        /* Without memory the truncated stack copy is delivered. */
    }

    target->deliver(env, instance_name, status, category, format, text);
    free(heap_buffer);
}
