"""General systems against fmpy, a master this project did not write.

A Dahlquist FMU built here from C (cosim-runner/tests/fixtures/dahlquist_fmu.c, gcc, its model
description cosim-runner/tests/fixtures/dahlquist.xml) runs alone and in a two-FMU loop with
Real, Integer and Boolean connections, Gauss-Seidel and Jacobi, in the runner and in a loop of
fmpy `FMU2Slave` objects with the same wiring and the same semantics (docs/systems.md,
section 'Master algorithm'): results must match bit for bit. And the SSP archive that
`cosim-runner export-ssp` writes for the default scenario loads and runs in fmpy's
`simulate_ssp` (fmpy 0.3.32, which validates SystemStructure.ssd against the SSP 1.0 schema).
"""

import json
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd, read_ssv

import interop_helpers as ih
from conftest import ROOT

FIXTURES = ROOT / "cosim-runner" / "tests" / "fixtures"


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("system")


@pytest.fixture(scope="module")
def dahlquist(work):
    """Dahlquist.fmu compiled and packed here."""
    library = work / "dahlquist.so"
    subprocess.run(
        ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC",
         "-fvisibility=hidden", "-O2", "-o", str(library), str(FIXTURES / "dahlquist_fmu.c")],
        check=True,
    )
    fmu = work / "Dahlquist.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(FIXTURES / "dahlquist.xml", "modelDescription.xml")
        z.write(library, "binaries/linux64/dahlquist.so")
    return fmu


def run_system(work, name: str, system: dict) -> ih.Results:
    config = work / f"{name}.json"
    config.write_text(json.dumps(system, indent=2))
    out = ih.run_runner(work / name, config=config)
    return ih.read_results(out / "results.csv")


class Slave:
    """One fmpy FMU2Slave instance with its variables by name."""

    def __init__(self, fmu, unzipdir, md, name, parameters):
        self.variables = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        for variable, value in parameters.items():
            self.set(variable, value)
        self.outputs = [v for v in md.modelVariables if v.causality == "output"]

    def get(self, name):
        v = self.variables[name]
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type == "Integer":
            return self.fmu.getInteger([v.valueReference])[0]
        return self.fmu.getBoolean([v.valueReference])[0]

    def set(self, name, value):
        v = self.variables[name]
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Integer":
            self.fmu.setInteger([v.valueReference], [int(value)])
        else:
            self.fmu.setBoolean([v.valueReference], [bool(value)])


def fmpy_loop(fmu, system: dict) -> np.ndarray:
    """The runner's master algorithm written with fmpy: parameters, setup, initialization
    passing each instance's outputs in step order, then per step Gauss-Seidel (step one
    instance, pass its outputs) or Jacobi (step all, pass all); a row of every instance's
    outputs at every point."""
    md = read_model_description(str(fmu))
    unzipdir = extract(str(fmu))
    try:
        slaves = {i["name"]: Slave(fmu, unzipdir, md, i["name"], i.get("parameters", {}))
                  for i in system["instances"]}
        order = [i["name"] for i in system["instances"]]
        links = [(a.split(".", 1), b.split(".", 1)) for a, b in system.get("connections", [])]

        def push(source):
            for (a, y), (b, u) in links:
                if a == source:
                    slaves[b].set(u, slaves[a].get(y))

        start, stop, h = system.get("start", 0.0), system["stop"], system["step"]
        for s in slaves.values():
            s.fmu.setupExperiment(startTime=start, stopTime=stop)
            s.fmu.enterInitializationMode()
        for name in order:
            push(name)
        for s in slaves.values():
            s.fmu.exitInitializationMode()

        def row(t):
            return [t] + [float(slaves[n].get(v.name)) for n in order for v in slaves[n].outputs]

        steps = round((stop - start) / h)
        rows = [row(start)]
        for k in range(steps):
            tc = start + k * h
            if system.get("coupling", "gauss-seidel") == "gauss-seidel":
                for name in order:
                    slaves[name].fmu.doStep(currentCommunicationPoint=tc, communicationStepSize=h)
                    push(name)
            else:
                for name in order:
                    slaves[name].fmu.doStep(currentCommunicationPoint=tc, communicationStepSize=h)
                for name in order:
                    push(name)
            rows.append(row(start + (k + 1) * h))
        for s in slaves.values():
            s.fmu.terminate()
            s.fmu.freeInstance()
        return np.array(rows, dtype=np.float64)
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def assert_bitwise(results: ih.Results, expected: np.ndarray):
    assert results.data.shape == expected.shape
    different = np.argwhere(results.data.view(np.uint64) != expected.view(np.uint64))
    assert different.size == 0, (
        f"first difference at row {different[0][0]}, column {results.columns[different[0][1]]}")


def test_one_dahlquist_fmu_alone_matches_fmpy_bit_for_bit(work, dahlquist):
    system = {"name": "alone", "stop": 5.0, "step": 0.01,
              "instances": [{"name": "d", "fmu": str(dahlquist), "parameters": {"k": 0.7}}]}
    results = run_system(work, "alone", system)
    assert results.columns == ["time", "d.x", "d.steps", "d.positive"]
    expected = fmpy_loop(dahlquist, system)
    assert_bitwise(results, expected)
    # The decay is real: x(5) = (1 - 0.007)^500.
    assert results.data[-1, 1] == pytest.approx((1 - 0.007) ** 500, rel=1e-12)


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_a_two_fmu_loop_matches_fmpy_bit_for_bit(work, dahlquist, coupling):
    system = {
        "name": f"loop-{coupling}", "stop": 4.0, "step": 0.01, "coupling": coupling,
        "instances": [
            {"name": "a", "fmu": str(dahlquist), "parameters": {"k": 0.5}},
            {"name": "b", "fmu": str(dahlquist), "parameters": {"k": 2.0, "x0": -1.0}},
        ],
        "connections": [["a.x", "b.u"], ["b.x", "a.u"], ["b.steps", "a.gain_index"],
                        ["a.positive", "b.hold"]],
    }
    results = run_system(work, f"loop-{coupling}", system)
    expected = fmpy_loop(dahlquist, system)
    assert_bitwise(results, expected)
    # Both states move, and the Boolean hold froze b while a.x > 0 for some steps.
    b = results.data[:, results.columns.index("b.x")]
    assert np.count_nonzero(np.diff(b) == 0.0) > 0
    assert np.count_nonzero(np.diff(b) != 0.0) > 0


def test_export_ssp_of_the_default_scenario_loads_in_fmpy_simulate_ssp(work):
    ssp = work / "default.ssp"
    subprocess.run([str(ih.RUNNER), "export-ssp", "bump-disturbance-fuzzy", "--out", str(ssp)],
                   cwd=ROOT, check=True)
    ssd = read_ssd(str(ssp))  # validated against the SSP 1.0 schema
    assert [c.name for c in ssd.system.elements] == ["plant", "controller"]
    parameters = read_ssv(str(ssp), resource="resources/parameters.ssv")
    assert {p.name for p in parameters.parameters} >= {"plant.theta_start", "controller.fuzzy"}
    # fmpy's simulate_ssp applies only the parameter set it is given (not the SSD's bindings);
    # it steps every component on the previous inputs (Jacobi), with unconnected inputs at 0.
    result = simulate_ssp(str(ssp), stop_time=0.05, step_size=1e-4, parameter_set=parameters)
    names = result.dtype.names
    assert "plant.theta" in names and "controller.u" in names
    theta = result["plant.theta"]
    assert len(theta) >= 500 and np.all(np.isfinite(theta))
    # theta_start = 0.01 rad was applied, and the controller's torque moves the arm.
    assert theta[0] == pytest.approx(0.01, abs=1e-3)
    assert np.ptp(result["controller.u"]) > 0
