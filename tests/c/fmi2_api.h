/* The 34 FMI 2.0 Co-Simulation functions of one FMU library, each held in a
 * pointer of the official type from fmi2FunctionTypes.h, and helpers shared
 * by the C tests (loading, status names, a vprintf logger). */

#ifndef FMI2_API_H
#define FMI2_API_H

#include <stddef.h>
#include "fmi2FunctionTypes.h"

/* X-macro over every function an FMI 2.0 CS library must export:
 * 25 common functions followed by the 9 Co-Simulation ones. */
#define FMI2_CS_FUNCTIONS(X) \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) \
    X(FreeInstance) X(SetupExperiment) X(EnterInitializationMode) \
    X(ExitInitializationMode) X(Terminate) X(Reset) X(GetReal) \
    X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) \
    X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) \
    X(FreeFMUstate) X(SerializedFMUstateSize) X(SerializeFMUstate) \
    X(DeSerializeFMUstate) X(GetDirectionalDerivative) \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) \
    X(CancelStep) X(GetStatus) X(GetRealStatus) X(GetIntegerStatus) \
    X(GetBooleanStatus) X(GetStringStatus)

#define FMI2_API_FIELD(name) fmi2##name##TYPE *name;

typedef struct {
    void *handle;
    FMI2_CS_FUNCTIONS(FMI2_API_FIELD)
} Fmi2Api;

/* dlopen()s `library` and resolves all 34 symbols into `api`. Returns 0 on
 * success; otherwise prints every missing symbol and returns -1. */
int fmi2_api_load(const char *library, Fmi2Api *api);

/* dlclose()s the library. */
void fmi2_api_unload(Fmi2Api *api);

/* "fmi2OK", "fmi2Error", ... or "invalid status". */
const char *fmi2_status_name(fmi2Status status);

/* A real variadic fmi2CallbackLogger: formats the message with vprintf (the
 * FMU passes it as a format with arguments, e.g. "%s" and the text) and
 * prints it with the instance, status and category. */
void fmi2_print_logger(fmi2ComponentEnvironment env, fmi2String instance,
                       fmi2Status status, fmi2String category,
                       fmi2String message, ...);

#endif /* FMI2_API_H */
