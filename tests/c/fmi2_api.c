/* Loading an FMU library through dlopen/dlsym into the official types. */

#define _POSIX_C_SOURCE 200809L

#include "fmi2_api.h"

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>

int fmi2_api_load(const char *library, Fmi2Api *api)
{
    int missing = 0;
    api->handle = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (api->handle == NULL) {
        fprintf(stderr, "cannot dlopen %s: %s\n", library, dlerror());
        return -1;
    }
    /* Each symbol is stored in a pointer of its official type; the cast is
     * the only conversion from dlsym's void* (POSIX guarantees it works). */
#define FMI2_API_RESOLVE(name)                                             \
    api->name = (fmi2##name##TYPE *)dlsym(api->handle, "fmi2" #name);      \
    if (api->name == NULL) {                                               \
        fprintf(stderr, "%s does not export fmi2" #name "\n", library);   \
        missing++;                                                         \
    }
    FMI2_CS_FUNCTIONS(FMI2_API_RESOLVE)
#undef FMI2_API_RESOLVE
    if (missing > 0) {
        dlclose(api->handle);
        api->handle = NULL;
        return -1;
    }
    return 0;
}

void fmi2_api_unload(Fmi2Api *api)
{
    if (api->handle != NULL) {
        dlclose(api->handle);
        api->handle = NULL;
    }
}

const char *fmi2_status_name(fmi2Status status)
{
    switch (status) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    }
    return "invalid status";
}

void fmi2_print_logger(fmi2ComponentEnvironment env, fmi2String instance,
                       fmi2Status status, fmi2String category,
                       fmi2String message, ...)
{
    va_list args;
    (void)env;
    printf("  [%s] %s %s: ", instance != NULL ? instance : "?",
           fmi2_status_name(status), category != NULL ? category : "?");
    if (message != NULL) {
        va_start(args, message);
        vprintf(message, args);
        va_end(args);
    }
    putchar('\n');
}
