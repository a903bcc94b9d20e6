"""Checks shared by the interoperability tests, the cross-check script and the meta-test.

Every `check_*` function returns a list of problems (empty: the check passed) instead of
asserting, so that `test_interop_fmpy.py` can assert that the real FMUs pass and
`test_suite_catches_broken_fmu.py` can assert that a deliberately broken FMU does not, with the
very same code.

The masters written here follow the runner's documented call sequence (README.md, "Semantics a
user must know", and cosim-runner/src/master/run.rs):

- both FMUs: instantiate, set the scenario's parameters, setupExperiment(t0, stop),
  enterInitializationMode;
- initial exchange along the connections: plant outputs -> controller inputs, then
  controller u -> plant u; then exitInitializationMode (plant, then controller);
- step k over [t0 + k h, t0 + (k + 1) h] (the grid point t0 + k h, never a running sum):
  Gauss-Seidel: plant DoStep, plant outputs -> controller, controller DoStep, u -> plant;
  Jacobi: both DoStep, then both exchanges with the values at the new point;
- one recorded row at t0 and after every step.
"""

from __future__ import annotations

import csv
import ctypes
import json
import math
import pathlib
import shutil
import subprocess
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parent.parent


def fmi_failures_are_problems(check):
    """Makes a check report an FMI call that failed (fmpy raises FMICallException) as a
    problem instead of raising, so that a broken FMU fails the check the same way a wrong
    result does. Checks returning (problems, comparison) get an empty Comparison."""
    import functools

    from fmpy.fmi1 import FMICallException

    @functools.wraps(check)
    def wrapper(*args, **kwargs):
        try:
            return check(*args, **kwargs)
        except FMICallException as e:
            problem = f"{check.__name__}: an FMI call failed: {e}"
            if check.__annotations__.get("return", "").startswith("tuple"):
                return [problem], Comparison(problems=[problem])
            return [problem]

    return wrapper

RUNNER = ROOT / "target" / "release" / "cosim-runner"

#: A communication step that is a power of two (2^-13 s = 122.0703125 us, close to the default
#: 1e-4 s). With it, t0 + k h and (k + 1) h - k h are exact in binary floating point, so fmpy's
#: `simulate_fmu` (which steps by differences of grid points) calls DoStep with exactly the
#: runner's (tc, h) and the comparison can demand bit-identical results.
DYADIC_STEP = 2.0**-13

#: Signals measured by the controller, plant output name == controller input name (the runner's
#: standard wiring, cosim-runner/src/scenario/mod.rs `MEASURED`).
MEASURED = [
    "theta",
    "theta_dot",
    "q[1]",
    "q[2]",
    "q[3]",
    "q[4]",
    "q_dot[1]",
    "q_dot[2]",
    "q_dot[3]",
    "q_dot[4]",
    "w_tip",
]

#: The runner's default scenario "bump-disturbance-fuzzy" written out as a scenario JSON. The
#: test `test_the_written_default_scenario_is_the_builtin_one` proves that the runner produces
#: the same results.csv from this file as from the built-in scenario, so the fmpy masters below
#: (which take their parameters and wiring from this dict) run exactly the runner's scenario.
DEFAULT_SCENARIO = {
    "name": "bump-disturbance-fuzzy",
    "plant": {"parameters": {"theta_start": 0.01, "n_modes": 1, "disturbance": 1}},
    "controller": {"parameters": {"law": 0, "fuzzy": True, "trajectory": 0}},
    "connections": [[f"plant.{n}", f"controller.{n}"] for n in MEASURED]
    + [["controller.u", "plant.u"]],
    "start": 0.0,
    "stop": 10.0,
    "step": 1e-4,
    "coupling": "gauss-seidel",
}


# --------------------------------------------------------------------------------------------
# The runner and its results
# --------------------------------------------------------------------------------------------


@dataclass
class Results:
    """A results.csv: the column names and one float row per communication point."""

    columns: list[str]
    data: np.ndarray  # shape (rows, columns), float64, parsed with float() (correctly rounded)

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    @property
    def time(self) -> np.ndarray:
        return self.column("time")


def read_results(path: pathlib.Path) -> Results:
    """Reads a runner results.csv; every value parses back to the bits the runner wrote."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        columns = next(reader)
        rows = [[float(x) for x in row] for row in reader]
    return Results(columns, np.array(rows, dtype=np.float64).reshape(len(rows), len(columns)))


def write_scenario(path: pathlib.Path, scenario: dict) -> pathlib.Path:
    path.write_text(json.dumps(scenario, indent=2))
    return path


def run_runner(
    out: pathlib.Path,
    *,
    scenario: str | None = None,
    config: pathlib.Path | None = None,
    coupling: str | None = None,
    step: float | None = None,
    stop: float | None = None,
    plant: pathlib.Path | None = None,
    controller: pathlib.Path | None = None,
) -> pathlib.Path:
    """Runs `cosim-runner run` from the repository root; returns the output folder.

    A run whose only fault is a check expected to hold that failed exits 1 after writing its
    files; that is accepted here, since the callers judge the verification themselves
    (`check_runner_verification`). Raises AssertionError with the runner's output on any other
    non-zero exit."""
    if not RUNNER.exists():
        raise AssertionError(f"{RUNNER} is missing: run `make runner` first")
    command = [str(RUNNER), "run"]
    if scenario is not None:
        command.append(scenario)
    if config is not None:
        command += ["--config", str(config)]
    command += ["--out", str(out)]
    for flag, value in [
        ("--coupling", coupling),
        ("--step", None if step is None else repr(step)),
        ("--stop", None if stop is None else repr(stop)),
        ("--plant", plant),
        ("--controller", controller),
    ]:
        if value is not None:
            command += [flag, str(value)]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)
    checks_failed = (
        done.returncode == 1
        and "checks expected to hold failed" in done.stderr
        and (out / "verification.json").is_file()
    )
    if done.returncode != 0 and not checks_failed:
        raise AssertionError(
            f"{' '.join(command)} exited with {done.returncode}:\n{done.stdout}\n{done.stderr}"
        )
    return out


def check_runner_verification(out: pathlib.Path) -> list[str]:
    """The runner's live verifier (verification.json) found no check that was expected to hold
    and failed. A run whose verifier rejects it is no reference for the comparisons below."""
    report = json.loads((out / "verification.json").read_text())
    checks = report.get("checks", [])
    problems = [
        f"{out}: runner check {c['name']} failed ({c.get('violation_count')} violations)"
        for c in checks
        if c["expected_to_hold"] and not c["held"]
    ]
    if not checks:
        problems.append(f"{out}/verification.json lists no checks")
    if not report.get("summary", {}).get("as_expected", False) and not problems:
        problems.append(f"{out}: the runner's verification is not as expected")
    return problems


# --------------------------------------------------------------------------------------------
# Comparing tables
# --------------------------------------------------------------------------------------------


@dataclass
class Comparison:
    """Largest deviation of one table from another: relative to each reference value, and
    absolute relative to the column's largest magnitude."""

    max_relative: float = 0.0
    max_scaled: float = 0.0
    worst: str = ""
    problems: list[str] = field(default_factory=list)


def compare_tables(
    reference: Results,
    columns: list[str],
    data: np.ndarray,
    rtol: float,
    what: str,
    scaled: bool = False,
) -> Comparison:
    """Compares `data` (same rows as `reference`) with `reference` on every named column at
    every row.

    Default: |x - x_ref| <= rtol |x_ref| at every row (a zero reference must be matched
    exactly). With `scaled`: |x - x_ref| <= rtol max|x_ref| over the column, for comparisons
    where rounding differences are expected and values cross zero. The first violation of each
    column is reported with its row, time and both values."""
    result = Comparison()
    if data.shape[0] != reference.data.shape[0]:
        result.problems.append(
            f"{what}: {data.shape[0]} rows, the reference has {reference.data.shape[0]}"
        )
        return result
    time = reference.time
    for j, name in enumerate(columns):
        if name not in reference.columns:
            result.problems.append(f"{what}: the reference has no column {name}")
            continue
        ref = reference.column(name)
        got = data[:, j]
        both_nan = np.isnan(ref) & np.isnan(got)
        deviation = np.where(both_nan, 0.0, np.abs(got - ref))
        deviation = np.where(np.isnan(deviation), np.inf, deviation)
        scale = float(np.max(np.abs(ref[np.isfinite(ref)]), initial=0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = np.where(deviation == 0.0, 0.0, deviation / np.abs(ref))
            by_scale = np.where(deviation == 0.0, 0.0, deviation / scale)
        if relative.max(initial=0.0) > result.max_relative:
            result.max_relative = float(relative.max())
            result.worst = name
        result.max_scaled = max(result.max_scaled, float(by_scale.max(initial=0.0)))
        measure = by_scale if scaled else relative
        bad = np.nonzero(measure > rtol)[0]
        if bad.size:
            i = int(bad[0])
            result.problems.append(
                f"{what}: column {name}: first deviation beyond {rtol:g}"
                f" {'of the column scale' if scaled else 'relative'} at row {i}"
                f" (t = {float(time[i])!r}): got {float(got[i])!r},"
                f" reference {float(ref[i])!r}; {bad.size} of {len(ref)} rows deviate,"
                f" worst {float(measure.max()):.3g}"
            )
    return result


# --------------------------------------------------------------------------------------------
# fmpy FMU2Slave masters
# --------------------------------------------------------------------------------------------


class Slave:
    """One FMU instance driven through fmpy's FMU2Slave, with name -> value reference lookup and
    preallocated ctypes buffers for the exchange (fmpy's own low-level fmi2* wrappers)."""

    def __init__(self, fmu: pathlib.Path, unzipdir: pathlib.Path, instance_name: str):
        self.md = read_model_description(str(fmu))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.unzipdir = unzipdir
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(unzipdir),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate()

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def set_parameters(self, parameters: dict):
        for name, value in parameters.items():
            variable = self.variables[name]
            if variable.type == "Real":
                self.slave.setReal([variable.valueReference], [float(value)])
            elif variable.type in ("Integer", "Enumeration"):
                self.slave.setInteger([variable.valueReference], [int(value)])
            elif variable.type == "Boolean":
                self.slave.setBoolean([variable.valueReference], [bool(value)])
            else:
                raise ValueError(f"{name}: {variable.type} parameters are not supported")

    def reals(self, names: list[str]) -> "RealBuffer":
        return RealBuffer(self.slave, [self.vr(n) for n in names])

    def free(self):
        self.slave.freeInstance()


class RealBuffer:
    """Get/Set of a fixed list of Real value references through fmpy's fmi2GetReal/fmi2SetReal."""

    def __init__(self, slave: FMU2Slave, vrs: list[int]):
        self.slave = slave
        self.n = len(vrs)
        self.vrs = (ctypes.c_uint32 * self.n)(*vrs)
        self.values = (ctypes.c_double * self.n)()

    def get(self) -> "RealBuffer":
        self.slave.fmi2GetReal(self.slave.component, self.vrs, self.n, self.values)
        return self

    def set_from(self, other: "RealBuffer"):
        self.slave.fmi2SetReal(self.slave.component, self.vrs, self.n, other.values)


class CoSimulation:
    """Both FMUs of a scenario, initialized like the runner does it, stepped on t0 + k h."""

    def __init__(
        self,
        plant_fmu: pathlib.Path,
        controller_fmu: pathlib.Path,
        scenario: dict,
        columns: list[str],
        workdir: pathlib.Path,
        initialize: bool = True,
    ):
        self.scenario = scenario
        self.t0 = float(scenario["start"])
        self.h = float(scenario["step"])
        self.stop = float(scenario["stop"])
        self.plant = Slave(plant_fmu, unzip(plant_fmu, workdir / "plant"), "plant")
        self.controller = Slave(
            controller_fmu, unzip(controller_fmu, workdir / "controller"), "controller"
        )
        sides = {"plant": self.plant, "controller": self.controller}
        to_controller = [c for c in scenario["connections"] if c[0].startswith("plant.")]
        to_plant = [c for c in scenario["connections"] if c[0].startswith("controller.")]
        name = lambda endpoint: endpoint.split(".", 1)[1]  # noqa: E731
        self.plant_out = self.plant.reals([name(a) for a, _ in to_controller])
        self.controller_in = self.controller.reals([name(b) for _, b in to_controller])
        self.controller_out = self.controller.reals([name(a) for a, _ in to_plant])
        self.plant_in = self.plant.reals([name(b) for _, b in to_plant])
        # Recorded columns, in the runner's order: fetched per side, then laid out.
        self.columns = columns
        recorded = {"plant": [], "controller": []}
        self.layout = []
        for column in columns[1:]:
            side, variable = column.split(".", 1)
            recorded[side].append(variable)
            self.layout.append((side, len(recorded[side]) - 1))
        self.recorded = {side: sides[side].reals(names) for side, names in recorded.items()}
        self.k = 0
        if initialize:
            self.initialize()

    def initialize(self):
        self.plant.set_parameters(self.scenario["plant"]["parameters"])
        self.controller.set_parameters(self.scenario["controller"]["parameters"])
        for member in (self.plant, self.controller):
            member.slave.setupExperiment(startTime=self.t0, stopTime=self.stop)
            member.slave.enterInitializationMode()
        self.plant_to_controller()
        self.controller_to_plant()
        for member in (self.plant, self.controller):
            member.slave.exitInitializationMode()

    def plant_to_controller(self):
        self.controller_in.set_from(self.plant_out.get())

    def controller_to_plant(self):
        self.plant_in.set_from(self.controller_out.get())

    @property
    def time(self) -> float:
        return self.t0 + self.k * self.h

    def row(self) -> list[float]:
        values = {side: list(buffer.get().values) for side, buffer in self.recorded.items()}
        return [self.time] + [values[side][i] for side, i in self.layout]

    def step(self, coupling: str):
        tc = self.time
        plant, controller = self.plant.slave, self.controller.slave
        if coupling == "gauss-seidel":
            plant.fmi2DoStep(plant.component, tc, self.h, 0)
            self.plant_to_controller()
            controller.fmi2DoStep(controller.component, tc, self.h, 0)
            self.controller_to_plant()
        elif coupling == "jacobi":
            plant.fmi2DoStep(plant.component, tc, self.h, 0)
            controller.fmi2DoStep(controller.component, tc, self.h, 0)
            self.plant_out.get()
            self.controller_out.get()
            self.controller_in.set_from(self.plant_out)
            self.plant_in.set_from(self.controller_out)
        else:
            raise ValueError(coupling)
        self.k += 1

    def run(self, steps: int, coupling: str, record_first: bool = True) -> list[list[float]]:
        rows = [self.row()] if record_first else []
        for _ in range(steps):
            self.step(coupling)
            rows.append(self.row())
        return rows

    def get_states(self):
        return [m.slave.getFMUstate() for m in (self.plant, self.controller)]

    def set_states(self, states, k: int):
        for member, state in zip((self.plant, self.controller), states):
            member.slave.setFMUstate(state)
        self.k = k

    def free(self):
        for member in (self.plant, self.controller):
            member.free()


def unzip(fmu: pathlib.Path, directory: pathlib.Path) -> pathlib.Path:
    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir(parents=True)
    return pathlib.Path(extract(str(fmu), unzipdir=str(directory)))


def steps_of(scenario: dict) -> int:
    steps = (scenario["stop"] - scenario["start"]) / scenario["step"]
    assert abs(steps - round(steps)) < 1e-6 * max(1.0, round(steps)), scenario
    return int(round(steps))


@fmi_failures_are_problems
def check_master_matches_runner(
    plant_fmu: pathlib.Path,
    controller_fmu: pathlib.Path,
    scenario: dict,
    runner_results: Results,
    workdir: pathlib.Path,
    rtol: float = 1e-12,
) -> tuple[list[str], Comparison]:
    """An fmpy FMU2Slave master with the scenario's coupling reproduces the runner's results.csv
    on every recorded column at every row to `rtol` relative."""
    sim = CoSimulation(plant_fmu, controller_fmu, scenario, runner_results.columns, workdir)
    try:
        rows = sim.run(steps_of(scenario), scenario["coupling"])
    finally:
        sim.free()
    data = np.array(rows)
    what = f"fmpy {scenario['coupling']} master vs runner"
    comparison = compare_tables(runner_results, runner_results.columns, data, rtol, what)
    return comparison.problems, comparison


def check_trajectory_moves(results: Results, names: list[str]) -> list[str]:
    """Each named column changes over the run: a frozen trajectory proves nothing."""
    problems = []
    for name in names:
        column = results.column(name)
        if np.all(column == column[0]):
            problems.append(f"column {name} is constant ({column[0]!r}) over the whole run")
    return problems


# --------------------------------------------------------------------------------------------
# FMU state: get/set and serialize/deserialize through fmpy
# --------------------------------------------------------------------------------------------


@fmi_failures_are_problems
def check_state_restore(
    plant_fmu: pathlib.Path,
    controller_fmu: pathlib.Path,
    scenario: dict,
    columns: list[str],
    workdir: pathlib.Path,
    k1: int,
    k2: int,
) -> list[str]:
    """getFMUstate at t1 = t0 + k1 h, run to t2, setFMUstate, rerun: the rerun's rows are
    bit-identical to the first run's; serializeFMUstate at t1, deSerializeFMUstate into freshly
    instantiated FMUs and run from there: bit-identical too, and the serialized bytes of the
    restored state equal the original's. The first run must move (else nothing is proved)."""
    problems = []
    sim = CoSimulation(plant_fmu, controller_fmu, scenario, columns, workdir / "a")
    coupling = scenario["coupling"]
    try:
        sim.run(k1, coupling)
        states = sim.get_states()
        serialized = [
            m.slave.serializeFMUstate(s) for m, s in zip((sim.plant, sim.controller), states)
        ]
        first = np.array(sim.run(k2 - k1, coupling))
        if np.all(first[1:, 1:] == first[0, 1:]):
            problems.append(f"state check: nothing changed between step {k1} and step {k2}")
        sim.set_states(states, k1)
        again = np.array(sim.run(k2 - k1, coupling))
        problems += _identical(first, again, "setFMUstate: rerun after restore")
        for member, state in zip((sim.plant, sim.controller), states):
            member.slave.freeFMUstate(state)
    finally:
        sim.free()

    fresh = CoSimulation(
        plant_fmu, controller_fmu, scenario, columns, workdir / "b", initialize=False
    )
    try:
        restored = []
        for member, blob in zip((fresh.plant, fresh.controller), serialized):
            state = member.slave.deSerializeFMUstate(blob)
            member.slave.setFMUstate(state)
            restored.append(state)
        for member, state, blob in zip((fresh.plant, fresh.controller), restored, serialized):
            again_blob = member.slave.serializeFMUstate(state)
            if again_blob != blob:
                problems.append(
                    f"{member.md.modelName}: serializing the deserialized state gives other bytes"
                    f" ({len(again_blob)} vs {len(blob)} bytes)"
                )
            member.slave.freeFMUstate(state)
        fresh.k = k1
        replay = np.array(fresh.run(k2 - k1, coupling))
        problems += _identical(first, replay, "deSerializeFMUstate into a fresh instance: run")
    finally:
        fresh.free()
    return problems


def _identical(expected: np.ndarray, got: np.ndarray, what: str) -> list[str]:
    if expected.shape != got.shape:
        return [f"{what}: shape {got.shape} != {expected.shape}"]
    same = (expected == got) | (np.isnan(expected) & np.isnan(got))
    if same.all():
        return []
    i, j = map(int, np.argwhere(~same)[0])
    return [
        f"{what}: not bit-identical, first at row {i} column {j}: {got[i, j]!r} !="
        f" {expected[i, j]!r} ({int((~same).sum())} values differ)"
    ]


# --------------------------------------------------------------------------------------------
# DoStep argument checks through fmpy
# --------------------------------------------------------------------------------------------


def check_invalid_steps_rejected(fmu: pathlib.Path, parameters: dict, workdir) -> list[str]:
    """DoStep with h = 0, h < 0, h = NaN or a first tc other than the start time returns
    fmi2Error (fmpy raises FMICallException with the status). After fmi2Error only Reset and
    FreeInstance are allowed, so each case uses a fresh instance."""
    from fmpy.fmi1 import FMICallException

    problems = []
    cases = [("h = 0", 0.0, 0.0), ("h < 0", 0.0, -1e-4), ("h = NaN", 0.0, math.nan),
             ("tc off the grid", 0.5, 1e-4)]
    for label, tc, h in cases:
        member = Slave(fmu, unzip(fmu, workdir / "invalid"), "invalid")
        try:
            member.set_parameters(parameters)
            member.slave.setupExperiment(startTime=0.0, stopTime=10.0)
            member.slave.enterInitializationMode()
            member.slave.exitInitializationMode()
            try:
                member.slave.fmi2DoStep(member.slave.component, tc, h, 0)
                problems.append(f"{fmu.name}: DoStep with {label} did not fail")
            except FMICallException as e:
                if e.status != 3:  # fmi2Error
                    problems.append(f"{fmu.name}: DoStep with {label} returned {e.status}, not 3")
        finally:
            member.free()
    return problems


# --------------------------------------------------------------------------------------------
# fmpy.simulate_fmu: each FMU alone, driven by recorded signals
# --------------------------------------------------------------------------------------------


def plant_input_table(results: Results) -> np.ndarray:
    """The plant's inputs as fmpy input signals: u at every communication point t_k is the
    controller's u recorded at t_k (the value the runner set before the plant's DoStep(t_k, h));
    tau_d is not connected in the scenario and stays 0.

    fmpy applies inputs at t_k right before DoStep(t_k, h) and interpolates linearly between
    samples; at a sample time the weight of the previous sample is exactly 0, so the plant gets
    exactly the recorded value, held by the FMU over the step."""
    table = np.zeros(len(results.time), dtype=[("time", np.float64), ("u", np.float64),
                                               ("tau_d", np.float64)])
    table["time"] = results.time
    table["u"] = results.column("controller.u")
    return table


def controller_input_table(results: Results) -> np.ndarray:
    """The controller's inputs as fmpy input signals, shifted by one step.

    In Gauss-Seidel the controller's DoStep(t_k, h) reads the plant's outputs at t_k + h, and
    its initialization reads them at t0. fmpy sets the inputs at t_k before DoStep(t_k, h)
    (which is why its recorded inputs lag one step), so the table holds the plant's outputs at
    t_(k+1) at time t_k. The initialization value at t0 is given as a left value of a
    discontinuity at t0 (fmpy applies left values in initialization mode and right values
    before a step), preceded by one sample at t0 - h so that t0 is not the table's first time
    (fmpy holds the first sample without looking for a discontinuity there)."""
    names = MEASURED + ["theta_d_in", "theta_d_dot_in", "theta_d_ddot_in"]
    t = results.time
    h = t[1] - t[0]
    n = len(t)
    table = np.zeros(n + 1, dtype=[("time", np.float64)] + [(m, np.float64) for m in names])
    table["time"][0] = t[0] - h
    table["time"][1] = t[0]
    table["time"][2:] = t[:-1]
    for name in MEASURED:
        measured = results.column(f"plant.{name}")
        table[name][:2] = measured[0]
        table[name][2:] = measured[1:]
    return table


@fmi_failures_are_problems
def check_simulate_fmu_alone(
    side: str,
    fmu: pathlib.Path,
    scenario: dict,
    runner_results: Results,
    rtol: float,
    scaled: bool = False,
) -> tuple[list[str], Comparison]:
    """fmpy.simulate_fmu runs one FMU alone on the runner's grid, with its inputs taken from the
    runner's Gauss-Seidel results.csv (plant: the recorded u; controller: the recorded plant
    outputs), and reproduces that FMU's recorded columns at every row to `rtol` (relative to
    each value, or with `scaled` to each column's largest magnitude)."""
    from fmpy import simulate_fmu

    columns = [c for c in runner_results.columns if c.startswith(side + ".")]
    names = [c.split(".", 1)[1] for c in columns]
    table = plant_input_table(runner_results) if side == "plant" else controller_input_table(
        runner_results)
    t = runner_results.time
    result = simulate_fmu(
        str(fmu),
        start_time=float(t[0]),
        stop_time=float(t[-1]),
        output_interval=float(scenario["step"]),
        start_values=dict(scenario[side]["parameters"]),
        input=table,
        output=names,
    )
    data = np.column_stack([result[n] for n in names]) if names else np.zeros((len(result), 0))
    problems = []
    if not np.array_equal(result["time"], t):
        problems.append(
            f"simulate_fmu({fmu.name}): its {len(result)} output times are not the runner's"
            f" {len(t)} communication points"
        )
        return problems, Comparison(problems=problems)
    comparison = compare_tables(
        runner_results, columns, data, rtol, f"simulate_fmu({fmu.name}) vs runner", scaled
    )
    return problems + comparison.problems, comparison


# --------------------------------------------------------------------------------------------
# FMI cross-check layout
# --------------------------------------------------------------------------------------------


def check_crosscheck_tree(out: pathlib.Path, expected_fmus: int) -> list[str]:
    """fmpy's validation of a cross-check vendor tree (fmpy.cross_check.validate_vendor_repo,
    the check the fmi-cross-check repository runs on submissions) finds no problem, and it
    found the expected number of exported FMUs."""
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    fmu_count, _result_count, problems = validate_repo(str(out))
    problems = list(problems)
    if fmu_count != expected_fmus:
        problems.append(f"{out}: fmpy validated {fmu_count} FMUs, expected {expected_fmus}")
    return problems


@fmi_failures_are_problems
def check_crosscheck_reproduces(
    model_dir: pathlib.Path, rtol: float
) -> tuple[list[str], Comparison]:
    """An importer following the cross-check rules reproduces `<Model>_ref.csv`: fmpy simulates
    `<Model>.fmu` alone with the inputs of `<Model>_in.csv` and the StartTime, StopTime and
    StepSize of `<Model>_ref.opt` (as fmpy's cross_check does), and every reference signal is
    matched at every reference row to `rtol` of the signal's largest magnitude.

    Returns the problems and the comparison (its max_scaled is the largest deviation)."""
    from fmpy import simulate_fmu
    from fmpy.util import read_csv, read_ref_opt_file

    model = model_dir.name
    opts = read_ref_opt_file(str(model_dir / f"{model}_ref.opt"))
    reference = read_csv(str(model_dir / f"{model}_ref.csv"))
    inputs_file = model_dir / f"{model}_in.csv"
    inputs = read_csv(str(inputs_file)) if inputs_file.exists() else None
    md = read_model_description(str(model_dir / f"{model}.fmu"))
    parameters = _readme_parameters(model_dir / "README.md", md)
    outputs = list(reference.dtype.names[1:])
    result = simulate_fmu(
        str(model_dir / f"{model}.fmu"),
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        start_values=parameters,
        input=inputs,
        output=outputs,
    )
    ref = Results(["time"] + outputs, np.column_stack([reference[n] for n in reference.dtype.names]))
    problems = []
    if len(result) != len(reference) or not np.allclose(result["time"], reference["time"],
                                                        rtol=0, atol=1e-12):
        problems.append(f"{model}: simulated times do not match the reference's")
        return problems, Comparison(problems=problems)
    data = np.column_stack([result[n] for n in outputs])
    comparison = compare_tables(ref, outputs, data, rtol, f"cross-check {model}", scaled=True)
    return problems + comparison.problems, comparison


def _readme_parameters(readme: pathlib.Path, md) -> dict:
    """The parameters listed in a model folder's README.md ("- `name` = value" lines)."""
    import re

    types = {v.name: v.type for v in md.modelVariables}
    parameters = {}
    for name, value in re.findall(r"^- `([^`]+)` = (\S+)$", readme.read_text(), re.M):
        kind = types[name]
        if kind == "Boolean":
            parameters[name] = value == "true"
        elif kind in ("Integer", "Enumeration"):
            parameters[name] = int(float(value))
        else:
            parameters[name] = float(value)
    return parameters
