"""The interop suite fails on a broken FMU: a test of the tests.

A small C shim (compiled here with gcc against the FMI 2.0 headers shipped in fmpy) exports
all 34 fmi2 functions and forwards each one to the real FlexibleLink library, which it loads
with dlopen from the same folder of the FMU. It is packed with the real modelDescription.xml
into a copy of FlexibleLink.fmu. Compiled with SHIM_MODE it breaks one thing:

- passthrough: nothing (the control: every check must pass, so a failure below is caused by
  the breakage and not by the shim);
- frozen: fmi2DoStep returns fmi2OK without stepping;
- accepts_bad_h: fmi2DoStep returns fmi2OK for h <= 0 or NaN h, without stepping;
- no_restore: fmi2SetFMUstate returns fmi2OK without restoring.

The checks run on it are the functions of interop_helpers.py that test_interop_fmpy.py runs on
the real FMUs; here each must report a problem. References (runner results, cross-check files)
are made with the real FMUs, as in the real suite.
"""

import shutil
import subprocess
import zipfile

import fmpy
import pytest

import interop_helpers as ih
from conftest import DIST, FMI2_FUNCTIONS, ROOT

MODES = {"passthrough": 0, "frozen": 1, "accepts_bad_h": 2, "no_restore": 3}

SHIM_C = r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define REAL_LIBRARY "FlexibleLink_real.so"

static void *real_library(void) {
    static void *handle;
    if (handle == NULL) {
        Dl_info info;
        char path[4096];
        if (dladdr((void *)&fmi2GetVersion, &info) == 0 || info.dli_fname == NULL) abort();
        snprintf(path, sizeof path, "%s", info.dli_fname);
        char *slash = strrchr(path, '/');
        size_t at = slash ? (size_t)(slash + 1 - path) : 0;
        snprintf(path + at, sizeof path - at, "%s", REAL_LIBRARY);
        handle = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
        if (handle == NULL) {
            fprintf(stderr, "shim: %s\n", dlerror());
            abort();
        }
    }
    return handle;
}

static void *real_symbol(const char *name) {
    void *f = dlsym(real_library(), name);
    if (f == NULL) abort();
    return f;
}

#define REAL(name) ((name##TYPE *)real_symbol(#name))

typedef const fmi2ValueReference cvr;

const char *fmi2GetTypesPlatform(void) { return REAL(fmi2GetTypesPlatform)(); }
const char *fmi2GetVersion(void) { return REAL(fmi2GetVersion)(); }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    return REAL(fmi2SetDebugLogging)(c, on, n, cat);
}
fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging) {
    return REAL(fmi2Instantiate)(name, type, guid, resources, functions, visible, logging);
}
void fmi2FreeInstance(fmi2Component c) { REAL(fmi2FreeInstance)(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    return REAL(fmi2SetupExperiment)(c, tol_defined, tol, start, stop_defined, stop);
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return REAL(fmi2EnterInitializationMode)(c);
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return REAL(fmi2ExitInitializationMode)(c);
}
fmi2Status fmi2Terminate(fmi2Component c) { return REAL(fmi2Terminate)(c); }
fmi2Status fmi2Reset(fmi2Component c) { return REAL(fmi2Reset)(c); }
fmi2Status fmi2GetReal(fmi2Component c, cvr vr[], size_t n, fmi2Real v[]) {
    return REAL(fmi2GetReal)(c, vr, n, v);
}
fmi2Status fmi2GetInteger(fmi2Component c, cvr vr[], size_t n, fmi2Integer v[]) {
    return REAL(fmi2GetInteger)(c, vr, n, v);
}
fmi2Status fmi2GetBoolean(fmi2Component c, cvr vr[], size_t n, fmi2Boolean v[]) {
    return REAL(fmi2GetBoolean)(c, vr, n, v);
}
fmi2Status fmi2GetString(fmi2Component c, cvr vr[], size_t n, fmi2String v[]) {
    return REAL(fmi2GetString)(c, vr, n, v);
}
fmi2Status fmi2SetReal(fmi2Component c, cvr vr[], size_t n, const fmi2Real v[]) {
    return REAL(fmi2SetReal)(c, vr, n, v);
}
fmi2Status fmi2SetInteger(fmi2Component c, cvr vr[], size_t n, const fmi2Integer v[]) {
    return REAL(fmi2SetInteger)(c, vr, n, v);
}
fmi2Status fmi2SetBoolean(fmi2Component c, cvr vr[], size_t n, const fmi2Boolean v[]) {
    return REAL(fmi2SetBoolean)(c, vr, n, v);
}
fmi2Status fmi2SetString(fmi2Component c, cvr vr[], size_t n, const fmi2String v[]) {
    return REAL(fmi2SetString)(c, vr, n, v);
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    return REAL(fmi2GetFMUstate)(c, s);
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
#if SHIM_MODE == 3
    (void)c;
    (void)s;
    return fmi2OK; /* broken: claims to restore, restores nothing */
#else
    return REAL(fmi2SetFMUstate)(c, s);
#endif
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    return REAL(fmi2FreeFMUstate)(c, s);
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    return REAL(fmi2SerializedFMUstateSize)(c, s, size);
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t size) {
    return REAL(fmi2SerializeFMUstate)(c, s, b, size);
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size,
                                   fmi2FMUstate *s) {
    return REAL(fmi2DeSerializeFMUstate)(c, b, size, s);
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, cvr u[], size_t nu, cvr k[],
                                        size_t nk, const fmi2Real dk[], fmi2Real du[]) {
    return REAL(fmi2GetDirectionalDerivative)(c, u, nu, k, nk, dk, du);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, cvr vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    return REAL(fmi2SetRealInputDerivatives)(c, vr, n, order, v);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, cvr vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    return REAL(fmi2GetRealOutputDerivatives)(c, vr, n, order, v);
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real tc, fmi2Real h, fmi2Boolean no_set_prior) {
#if SHIM_MODE == 1
    (void)c;
    (void)tc;
    (void)h;
    (void)no_set_prior;
    return fmi2OK; /* broken: claims a step, takes none */
#else
#if SHIM_MODE == 2
    if (!(h > 0.0)) return fmi2OK; /* broken: accepts an invalid step size */
#endif
    return REAL(fmi2DoStep)(c, tc, h, no_set_prior);
#endif
}
fmi2Status fmi2CancelStep(fmi2Component c) { return REAL(fmi2CancelStep)(c); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    return REAL(fmi2GetStatus)(c, s, v);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    return REAL(fmi2GetRealStatus)(c, s, v);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    return REAL(fmi2GetIntegerStatus)(c, s, v);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    return REAL(fmi2GetBooleanStatus)(c, s, v);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    return REAL(fmi2GetStringStatus)(c, s, v);
}
"""

FMI2_HEADERS = ih.pathlib.Path(fmpy.__file__).parent / "c-code"


def build_shim_fmu(mode: str, directory) -> ih.pathlib.Path:
    """dist/FlexibleLink.fmu with its library replaced by the shim compiled in `mode`; the
    real library is kept in the archive as binaries/linux64/FlexibleLink_real.so."""
    directory.mkdir(parents=True, exist_ok=True)
    source = directory / "shim.c"
    source.write_text(SHIM_C)
    library = directory / "FlexibleLink.so"
    subprocess.run(
        ["gcc", "-std=gnu99", "-Wall", "-Wextra", "-Werror", "-O2", "-shared", "-fPIC",
         f"-DSHIM_MODE={MODES[mode]}", f"-I{FMI2_HEADERS}", str(source), "-o", str(library),
         "-ldl"],
        check=True, capture_output=True, text=True,
    )
    fmu = directory / "FlexibleLink.fmu"
    with zipfile.ZipFile(DIST / "FlexibleLink.fmu") as real, zipfile.ZipFile(
        fmu, "w", zipfile.ZIP_DEFLATED
    ) as broken:
        for entry in real.infolist():
            data = real.read(entry.filename)
            if entry.filename == "binaries/linux64/FlexibleLink.so":
                broken.writestr("binaries/linux64/FlexibleLink_real.so", data)
                broken.writestr(entry.filename, library.read_bytes())
            else:
                broken.writestr(entry, data)
    return fmu


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("broken")


@pytest.fixture(scope="module")
def shims(work):
    return {mode: build_shim_fmu(mode, work / mode) for mode in MODES}


@pytest.fixture(scope="module")
def references(work):
    """Runner results with the real FMUs: the dyadic-grid run of the simulate_fmu test and the
    cross-check folders, as the real suite makes them."""
    import sys

    s = dict(ih.DEFAULT_SCENARIO, stop=0.5, step=ih.DYADIC_STEP)
    out = ih.run_runner(work / "dyadic", config=ih.write_scenario(work / "dyadic.json", s))
    sys.path.insert(0, str(ROOT / "tests" / "crosscheck"))
    import make_crosscheck

    folders = make_crosscheck.make_crosscheck(
        work / "xc", DIST / "FlexibleLink.fmu", DIST / "FuzzyTSMC.fmu"
    )
    return s, ih.read_results(out / "results.csv"), folders[0]


def checks(shim, mode: str, work, references, controller_fmu) -> dict[str, list[str]]:
    """Runs the interop checks with `shim` as the plant; returns check name -> problems."""
    s, dyadic_results, plant_xc = references
    results = {}
    run = ih.run_runner(work / f"runner-{mode}", stop=2.5, plant=shim)
    results["runner verification"] = ih.check_runner_verification(run)
    results["simulate_fmu alone"] = ih.check_simulate_fmu_alone(
        "plant", shim, s, dyadic_results, rtol=0.0
    )[0]
    xc = work / f"xc-{mode}" / "FlexibleLink"
    shutil.copytree(plant_xc, xc)
    shutil.copyfile(shim, xc / "FlexibleLink.fmu")
    results["cross-check reproduction"] = ih.check_crosscheck_reproduces(xc, rtol=1e-10)[0]
    results["invalid steps"] = ih.check_invalid_steps_rejected(
        shim, ih.DEFAULT_SCENARIO["plant"]["parameters"], work / f"invalid-{mode}"
    )
    gs = dict(ih.DEFAULT_SCENARIO, stop=0.06)
    columns = ["time"] + [f"plant.{n}" for n in ih.MEASURED] + ["controller.u"]
    results["state restore"] = ih.check_state_restore(
        shim, controller_fmu, gs, columns, work / f"state-{mode}", k1=300, k2=600
    )
    return results


def test_the_shim_exports_exactly_the_34_functions(shims, work):
    """Each broken FMU is a complete FMU: its library exports exactly the 34 fmi2 functions."""
    for mode, fmu in shims.items():
        with zipfile.ZipFile(fmu) as archive:
            archive.extract("binaries/linux64/FlexibleLink.so", work / f"nm-{mode}")
        listing = subprocess.run(
            ["nm", "-D", "--defined-only", str(work / f"nm-{mode}/binaries/linux64/FlexibleLink.so")],
            check=True, capture_output=True, text=True,
        ).stdout
        assert sorted(line.split()[-1] for line in listing.splitlines()) == FMI2_FUNCTIONS


def test_the_passthrough_shim_passes_every_check(shims, work, references, controller_fmu):
    """Control: the shim that breaks nothing passes all checks, so the failures below come from
    the breakage alone."""
    problems = checks(shims["passthrough"], "passthrough", work, references, controller_fmu)
    assert problems == {name: [] for name in problems}


@pytest.mark.parametrize(
    "mode, caught_by",
    [
        ("frozen", ["runner verification", "simulate_fmu alone", "cross-check reproduction"]),
        ("accepts_bad_h", ["invalid steps"]),
        ("no_restore", ["state restore"]),
    ],
)
def test_the_checks_catch_a_broken_plant(mode, caught_by, shims, work, references,
                                         controller_fmu):
    """Each breakage makes the checks that test it report a problem (and the suite fail)."""
    problems = checks(shims[mode], mode, work, references, controller_fmu)
    for name in caught_by:
        assert problems[name], f"{mode}: the {name} check did not notice the broken FMU"
