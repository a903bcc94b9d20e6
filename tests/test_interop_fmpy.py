"""Interoperability: fmpy, a master this project did not write, against the runner.

fmpy drives the two FMUs alone (`simulate_fmu`) and together (its `FMU2Slave` objects in
Gauss-Seidel and Jacobi loops written in interop_helpers.py), and every result is compared with
the runner's results.csv. The checks live in interop_helpers.py so that
test_suite_catches_broken_fmu.py can show that they fail on a broken FMU.

Run length: the default scenario to SHORT_STOP = 2.5 s (25 000 steps of 1e-4 s), which covers
the reaching phase (about 0.04 s), the start of the bump at 1 s and the onset of the
disturbance at 2 s; the runner accepts the shorter stop time with `--stop`.
"""

import copy
import sys
import time

import numpy as np
import pytest

import interop_helpers as ih
from conftest import ROOT

SHORT_STOP = 2.5
#: For the simulate_fmu runs, which only need a stretch of the closed loop's signals.
ALONE_STOP = 0.5


def scenario(**changes) -> dict:
    s = copy.deepcopy(ih.DEFAULT_SCENARIO)
    s.update(changes)
    return s


def report(label: str, comparison: ih.Comparison, seconds: float):
    """Measured figures, shown with `pytest -s` (and in the final summary of -rA)."""
    print(
        f"\n{label}: max deviation {comparison.max_relative:.3g} relative"
        f" (worst column {comparison.worst or '-'}), {comparison.max_scaled:.3g} of the column"
        f" scale, {seconds:.2f} s",
        file=sys.stderr,
    )


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("interop")


@pytest.fixture(scope="module")
def gauss_seidel_run(work):
    """The runner on the written default scenario, Gauss-Seidel, to SHORT_STOP."""
    s = scenario(stop=SHORT_STOP)
    out = ih.run_runner(work / "gs", config=ih.write_scenario(work / "gs.json", s))
    return s, out, ih.read_results(out / "results.csv")


@pytest.fixture(scope="module")
def jacobi_run(work):
    """The runner on the same scenario with `--coupling jacobi`."""
    s = scenario(stop=SHORT_STOP, coupling="jacobi")
    out = ih.run_runner(
        work / "jacobi",
        config=ih.write_scenario(work / "jacobi.json", scenario(stop=SHORT_STOP)),
        coupling="jacobi",
    )
    return s, out, ih.read_results(out / "results.csv")


def test_the_written_default_scenario_is_the_builtin_one(work, gauss_seidel_run):
    """The scenario dict the fmpy masters use (parameters, wiring, grid) is the runner's
    built-in default scenario: the runner writes byte-identical results.csv for both, the run
    passes the runner's own verification, and the recorded signals move."""
    _, out, results = gauss_seidel_run
    builtin = ih.run_runner(work / "builtin", stop=SHORT_STOP)
    assert (builtin / "results.csv").read_bytes() == (out / "results.csv").read_bytes()
    assert ih.check_runner_verification(out) == []
    assert ih.check_trajectory_moves(
        results, ["plant.theta", "plant.w_tip", "controller.u", "controller.theta_d",
                  "plant.tau_d_total"]
    ) == []


def test_fmpy_gauss_seidel_master_reproduces_the_runner(work, plant_fmu, controller_fmu,
                                                        gauss_seidel_run):
    """fmpy FMU2Slave objects in a Gauss-Seidel loop (initial exchange like the runner, steps
    at t0 + k h) reproduce the runner's results.csv on every column at every row to 1e-12
    relative."""
    s, _, results = gauss_seidel_run
    started = time.perf_counter()
    problems, comparison = ih.check_master_matches_runner(
        plant_fmu, controller_fmu, s, results, work / "fmpy-gs", rtol=1e-12
    )
    report("fmpy Gauss-Seidel vs runner", comparison, time.perf_counter() - started)
    assert problems == []


def test_fmpy_jacobi_master_reproduces_the_runner_in_jacobi_mode(
    work, plant_fmu, controller_fmu, jacobi_run, gauss_seidel_run
):
    """The runner with `--coupling jacobi` and an fmpy Jacobi loop agree to 1e-12 relative
    everywhere, and the comparison tells the couplings apart: the Gauss-Seidel loop does not
    match the Jacobi results (the one step of delay changes u from the first step on)."""
    s, _, results = jacobi_run
    started = time.perf_counter()
    problems, comparison = ih.check_master_matches_runner(
        plant_fmu, controller_fmu, s, results, work / "fmpy-jacobi", rtol=1e-12
    )
    report("fmpy Jacobi vs runner --coupling jacobi", comparison, time.perf_counter() - started)
    assert problems == []
    gs = gauss_seidel_run[2]
    differ = ih.compare_tables(gs, ["controller.u"], results.column("controller.u")[:, None],
                               1e-12, "Jacobi u vs Gauss-Seidel u")
    assert differ.problems, "Jacobi and Gauss-Seidel runs gave the same u"


@pytest.fixture(scope="module")
def dyadic_run(work):
    """The runner on the default scenario at h = 2^-13 s to ALONE_STOP (4096 steps)."""
    s = scenario(stop=ALONE_STOP, step=ih.DYADIC_STEP)
    out = ih.run_runner(work / "dyadic", config=ih.write_scenario(work / "dyadic.json", s))
    return s, ih.read_results(out / "results.csv")


@pytest.fixture(scope="module")
def default_step_run(work):
    """The runner on the default scenario at the default h = 1e-4 s to ALONE_STOP."""
    s = scenario(stop=ALONE_STOP)
    out = ih.run_runner(work / "alone", config=ih.write_scenario(work / "alone.json", s))
    return s, ih.read_results(out / "results.csv")


@pytest.mark.parametrize("side", ["plant", "controller"])
def test_simulate_fmu_alone_is_bit_identical_on_a_dyadic_grid(side, plant_fmu, controller_fmu,
                                                              dyadic_run):
    """fmpy.simulate_fmu runs the plant with the recorded torque u (or the controller with the
    recorded plant outputs, one step ahead, see interop_helpers.controller_input_table) as a
    step-wise input table on the communication grid and reproduces that FMU's columns of the
    runner's closed-loop results.csv exactly (tolerance 0).

    Exactness needs fmpy to call DoStep with the runner's (tc, h): fmpy steps by
    (k + 1) h - k h, which equals h bitwise only when h is a power of two, hence h = 2^-13 s."""
    s, results = dyadic_run
    fmu = plant_fmu if side == "plant" else controller_fmu
    started = time.perf_counter()
    problems, comparison = ih.check_simulate_fmu_alone(side, fmu, s, results, rtol=0.0)
    report(f"simulate_fmu {side} alone, h = 2^-13", comparison, time.perf_counter() - started)
    assert problems == []


@pytest.mark.parametrize("side", ["plant", "controller"])
def test_simulate_fmu_alone_at_the_default_step(side, plant_fmu, controller_fmu,
                                                default_step_run):
    """The same at the default h = 1e-4 s, to 1e-10 of each column's largest magnitude.

    A tolerance is needed here, and only for one reason: fmpy's step sizes are differences of
    grid points, (k + 1) 1e-4 - k 1e-4, which differ from 1e-4 by a few ulps, so the FMUs
    integrate over slightly different intervals (measured: about 3e-14 of the column scale;
    relative to single values near a zero crossing it is larger, so the scale is the
    column's)."""
    s, results = default_step_run
    fmu = plant_fmu if side == "plant" else controller_fmu
    started = time.perf_counter()
    problems, comparison = ih.check_simulate_fmu_alone(side, fmu, s, results, rtol=1e-10,
                                                       scaled=True)
    report(f"simulate_fmu {side} alone, h = 1e-4", comparison, time.perf_counter() - started)
    assert problems == []


def test_fmu_state_get_set_and_serialize_restore_bit_identically(work, plant_fmu,
                                                                 controller_fmu,
                                                                 gauss_seidel_run):
    """Through fmpy, in the Gauss-Seidel loop: getFMUstate of both FMUs at t1 = 0.03 s, run to
    t2 = 0.06 s, setFMUstate, rerun: the rows from t1 to t2 are bit-identical. The states
    serialized at t1 and deserialized into freshly instantiated FMUs rerun the same rows
    bit-identically, and serialize back to the same bytes."""
    s, _, results = gauss_seidel_run
    problems = ih.check_state_restore(
        plant_fmu, controller_fmu, s, results.columns, work / "state", k1=300, k2=600
    )
    assert problems == []


@pytest.mark.parametrize("which", ["plant", "controller"])
def test_do_step_rejects_invalid_steps_through_fmpy(which, work, plant_fmu, controller_fmu):
    """fmi2DoStep with h = 0, h < 0, h = NaN or a first tc other than the start time returns
    fmi2Error to fmpy."""
    fmu = plant_fmu if which == "plant" else controller_fmu
    parameters = ih.DEFAULT_SCENARIO[which]["parameters"]
    assert ih.check_invalid_steps_rejected(fmu, parameters, work / f"invalid-{which}") == []


def test_crosscheck_files_validate_and_reproduce(tmp_path):
    """`make crosscheck`'s script writes the fmi-cross-check layout for both FMUs; fmpy's
    cross-check validation (validate_vendor_repo) finds no problem in it; and fmpy, importing
    each FMU alone from its folder as a cross-check importer would (inputs from _in.csv, grid
    from _ref.opt), reproduces _ref.csv to 1e-10 of each signal's scale (the tolerance of
    fmpy's step sizes, see test_simulate_fmu_alone_at_the_default_step)."""
    sys.path.insert(0, str(ROOT / "tests" / "crosscheck"))
    import make_crosscheck

    folders = make_crosscheck.make_crosscheck(
        tmp_path, ROOT / "dist" / "FlexibleLink.fmu", ROOT / "dist" / "FuzzyTSMC.fmu"
    )
    assert [f.name for f in folders] == ["FlexibleLink", "FuzzyTSMC"]
    for folder in folders:
        assert folder.relative_to(tmp_path).parts[:4] == ("fmus", "2.0", "cs", "linux64")
        names = sorted(p.name for p in folder.iterdir())
        m = folder.name
        assert names == sorted([f"{m}.fmu", f"{m}_in.csv", f"{m}_ref.csv", f"{m}_ref.opt",
                                "README.md"])
    assert ih.check_crosscheck_tree(tmp_path, expected_fmus=2) == []
    for folder in folders:
        problems, comparison = ih.check_crosscheck_reproduces(folder, rtol=1e-10)
        print(f"\ncross-check {folder.name}: {comparison.max_scaled:.3g} of the signal scale",
              file=sys.stderr)
        assert problems == []


def test_records_are_finite(gauss_seidel_run):
    """Guard for the comparisons above: NaN == NaN counts as equal there, so the reference
    itself must hold finite values only."""
    _, _, results = gauss_seidel_run
    assert np.isfinite(results.data).all()
