"""The FuzzyTSMC FMU under fmpy, a master this project did not write."""

import subprocess
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMI2_FUNCTIONS


def test_fmpy_validate_finds_no_problem(controller_fmu):
    assert validate_fmu(str(controller_fmu)) == []


def test_the_library_exports_exactly_the_34_fmi2_functions(controller_fmu, tmp_path):
    with zipfile.ZipFile(controller_fmu) as archive:
        archive.extract("binaries/linux64/FuzzyTSMC.so", tmp_path)
    library = tmp_path / "binaries/linux64/FuzzyTSMC.so"
    listing = subprocess.run(
        ["nm", "-D", "--defined-only", str(library)], check=True, capture_output=True, text=True
    ).stdout
    symbols = sorted(line.split()[-1] for line in listing.splitlines() if line.strip())
    assert len(FMI2_FUNCTIONS) == 34
    assert symbols == FMI2_FUNCTIONS


def test_default_experiment_step_is_1e_4(controller_fmu):
    md = read_model_description(str(controller_fmu))
    assert float(md.defaultExperiment.stepSize) == 1e-4
    assert md.coSimulation.canHandleVariableCommunicationStepSize


def test_simulate_the_controller_alone_from_an_input_table(controller_fmu):
    """A measured hub that lags the bump reference: u stays finite and reacts to the input."""
    t = np.linspace(0.0, 3.0, 301)
    theta = 0.15 * np.clip(t - 1.0, 0.0, None) ** 2 / 4.0
    columns = ["time", "theta", "theta_dot", "w_tip"]
    signals = np.zeros(len(t), dtype=[(name, np.float64) for name in columns])
    signals["time"] = t
    signals["theta"] = theta
    signals["theta_dot"] = np.gradient(theta, t)
    signals["w_tip"] = 1e-5 * np.sin(279.69 * t)
    result = simulate_fmu(
        str(controller_fmu),
        stop_time=3.0,
        output_interval=1e-3,
        input=signals,
        output=["u", "theta_d", "e"],
    )
    u = result["u"]
    assert len(u) >= 3000
    assert np.all(np.isfinite(u))
    assert np.all(np.isfinite(result["e"]))
    assert np.ptp(u) > 0.0, "u reacts to the measured and reference signals"
    # Before the bump starts (t0 = 1 s) reference and measurement are both 0 up to w_tip.
    assert np.all(result["theta_d"][result["time"] < 0.99] == 0.0)
    assert np.max(result["theta_d"]) > 0.1, "the bump reference rises towards its amplitude"
