/* Compile-only check that the cbindgen header of the export layer,
 * fmi2-export/include/fmi2_export.h, agrees with the official FMI 2.0
 * headers: both declare the same functions, so any prototype of
 * fmi2_export.h that differs from fmi2Functions.h is a "conflicting types"
 * error in this translation unit. */

#include "fmi2Functions.h"
#include "fmi2_export.h"

#include "fmi2_api.h"

/* Each exported function, as declared by both headers, initialises a
 * pointer of its official fmi2...TYPE: an incompatible pointer type fails
 * the build (-Werror), proving the typedefs used for dlsym in the other
 * tests describe the functions the FMUs define. */
#define HEADERS_AGREE_INIT(name) .name = fmi2##name,
const Fmi2Api headers_agree_table = {
    .handle = 0,
    FMI2_CS_FUNCTIONS(HEADERS_AGREE_INIT)
};
