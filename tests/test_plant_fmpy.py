"""The FlexibleLink FMU under fmpy, a master this project did not write (issue 2)."""

import subprocess
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMI2_FUNCTIONS, FMI2_MODEL_EXCHANGE_FUNCTIONS

# Linearised first frequency for N = 1, default parameters (docs/model.md, section 'Invariants').
OMEGA_1_N1 = 279.6910296


def test_fmpy_validate_finds_no_problem(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_the_library_exports_exactly_the_44_fmi2_functions_of_both_interfaces(plant_fmu, tmp_path):
    with zipfile.ZipFile(plant_fmu) as archive:
        archive.extract("binaries/linux64/FlexibleLink.so", tmp_path)
    library = tmp_path / "binaries/linux64/FlexibleLink.so"
    listing = subprocess.run(
        ["nm", "-D", "--defined-only", str(library)], check=True, capture_output=True, text=True
    ).stdout
    symbols = sorted(line.split()[-1] for line in listing.splitlines() if line.strip())
    assert symbols == sorted(FMI2_FUNCTIONS + FMI2_MODEL_EXCHANGE_FUNCTIONS)


def test_default_experiment_step_is_1e_4(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.defaultExperiment.stepSize == "0.0001" or float(md.defaultExperiment.stepSize) == 1e-4
    assert md.coSimulation.canHandleVariableCommunicationStepSize


def test_constant_torque_grows_the_hub_momentum_as_u_t(plant_fmu):
    """With u constant, momentum(t) = momentum(0) + u t (docs/model.md, section 'Invariants')."""
    u = 2e-4
    result = simulate_fmu(
        str(plant_fmu),
        stop_time=1.0,
        output_interval=1e-3,
        start_values={"u": u, "theta_dot_start": 0.05, "q_start[1]": 1e-4},
        output=["momentum", "theta", "w_tip"],
    )
    t = result["time"]
    momentum = result["momentum"]
    expected = momentum[0] + u * (t - t[0])
    scale = np.maximum(np.abs(momentum).max(), u * t[-1])
    assert np.max(np.abs(momentum - expected)) <= 1e-9 * scale


def test_free_vibration_frequency_in_w_tip(plant_fmu):
    """A released tip deflection vibrates at omega_1 (to 1e-3 relative), seen through fmpy."""
    result = simulate_fmu(
        str(plant_fmu),
        stop_time=0.5,
        output_interval=1e-5,
        start_values={"q_start[1]": 1e-4, "theta_start": 0.0},
        output=["w_tip"],
    )
    t, w = result["time"], result["w_tip"]
    w = w - w.mean()
    sign_change = np.nonzero(np.signbit(w[:-1]) != np.signbit(w[1:]))[0]
    crossings = t[sign_change] - w[sign_change] * (t[sign_change + 1] - t[sign_change]) / (
        w[sign_change + 1] - w[sign_change]
    )
    assert len(crossings) > 20
    half_periods = np.diff(crossings)
    omega = np.pi / half_periods.mean()
    assert abs(omega / OMEGA_1_N1 - 1.0) < 1e-3
