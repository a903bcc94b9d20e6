"""FlexibleLink as a Model Exchange FMU in fmpy's own solvers (issue 17), against the
Co-Simulation FMU of the same archive and against an independent reference: scipy's DOP853
(order 8) driving the Model Exchange interface directly at rtol 1e-12 and 1e-13."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy.validation import validate_fmu
from scipy.integrate import DOP853

from conftest import fmu_path

#: A 10 s torque profile: u steps at 0, 1, 3 and 5 s (input events for Model Exchange, held over
#: each communication step in Co-Simulation) and the built-in disturbance profile with d0 = 2e-3
#: N m, smooth and evaluated at fmi2SetTime resp. every integrator stage. A little structural
#: damping (beta_s = 5e-4 s, 7 % of critical for the first mode) lets the vibration that the
#: steps excite decay as in any real link. Undamped (UNDAMPED below), the 44 Hz vibration lasts
#: 440 periods and the comparison measures CVode's phase error of it (the tests against the
#: DOP853 reference find which side the difference belongs to).
PROFILE_TIMES = [0.0, 1.0, 1.0, 3.0, 3.0, 5.0, 5.0, 10.0]
PROFILE_U = [2e-3, 2e-3, -2e-3, -2e-3, 1e-3, 1e-3, 0.0, 0.0]
START = {"disturbance": 1, "d0": 2e-3, "beta_s": 5e-4}


#: The same profile undamped (beta_s = 0): the vibration the steps excite lasts the whole 10 s,
#: so a solver's phase error of the 44 Hz mode accumulates over 440 periods.
UNDAMPED = {**START, "beta_s": 0.0}
#: The pieces of PROFILE_U between its steps: (from, to, u).
PIECES = [(0.0, 1.0, 2e-3), (1.0, 3.0, -2e-3), (3.0, 5.0, 1e-3), (5.0, 10.0, 0.0)]
#: The comparison grid of the undamped profile [s].
GRID = np.arange(10001) * 1e-3


def torque_profile():
    signals = np.zeros(len(PROFILE_TIMES), dtype=[("time", np.float64), ("u", np.float64), ("tau_d", np.float64)])
    signals["time"] = PROFILE_TIMES
    signals["u"] = PROFILE_U
    return signals


class ModelExchangePlant:
    """The plant's Model Exchange interface driven directly (fmpy's FMU2Model), so that any
    integrator can run it: instantiate, start values, initialization, event mode (nothing to
    do), then continuous-time mode. `rate(t, x)` is fmi2SetTime, fmi2SetContinuousStates and
    fmi2GetDerivatives; `accept(t, x)` loads an accepted step and calls
    fmi2CompletedIntegratorStep."""

    def __init__(self, fmu, start_values):
        description = read_model_description(str(fmu))
        self.variables = {v.name: v for v in description.modelVariables}
        self.model = FMU2Model(guid=description.guid, unzipDirectory=extract(str(fmu)),
                               modelIdentifier=description.modelExchange.modelIdentifier,
                               instanceName="plant")
        self.model.instantiate()
        self.model.setupExperiment(startTime=0.0)
        self.model.enterInitializationMode()
        for name, value in start_values.items():
            self.set(name, value)
        self.model.exitInitializationMode()
        while self.model.newDiscreteStates()[0]:
            pass
        self.model.enterContinuousTimeMode()
        self.nx = description.numberOfContinuousStates
        self._x = np.zeros(self.nx)
        self._dx = np.zeros(self.nx)
        self.model.getContinuousStates(self._pointer(self._x), self.nx)
        self.start = self._x.copy()

    @staticmethod
    def _pointer(array):
        return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def set(self, name, value):
        variable = self.variables[name]
        if variable.type == "Integer":
            self.model.setInteger([variable.valueReference], [int(value)])
        else:
            self.model.setReal([variable.valueReference], [float(value)])

    def load(self, t, x):
        self.model.setTime(t)
        self._x[:] = x
        self.model.setContinuousStates(self._pointer(self._x), self.nx)

    def rate(self, t, x):
        self.load(t, x)
        self.model.getDerivatives(self._pointer(self._dx), self.nx)
        return self._dx.copy()

    def accept(self, t, x):
        self.load(t, x)
        enter_event_mode, terminate = self.model.completedIntegratorStep()
        assert not enter_event_mode and not terminate

    def outputs(self, names):
        return self.model.getReal([self.variables[name].valueReference for name in names])

    def free(self):
        self.model.terminate()
        self.model.freeInstance()


def dop853(plant, t0, t1, x0, rtol, on_step, grid=(), on_grid=None):
    """Integrates the plant's derivatives from (t0, x0) to t1 with scipy's DOP853 (explicit
    Runge-Kutta of order 8, step control on the 5th and 3rd order estimates) at `rtol`, with
    atol = 1e-18 (pure relative control). Calls `on_step(t, x)` after every accepted step and
    `on_grid(t, x)` at every point of `grid` in [t0, t1) from the 7th-order dense output.
    Returns the state at t1."""
    solver = DOP853(plant.rate, t0, x0, t1, rtol=rtol, atol=1e-18)
    pending = [t for t in grid if t0 <= t < t1]
    if pending and pending[0] == t0 and on_grid is not None:
        on_grid(t0, np.asarray(x0))
        pending.pop(0)
    while solver.status == "running":
        t_before = solver.t
        solver.step()
        assert solver.status != "failed", solver.message
        if on_grid is not None and pending and pending[0] <= solver.t:
            interpolant = solver.dense_output()
            while pending and pending[0] <= solver.t:
                t = pending.pop(0)
                assert t >= t_before
                on_grid(t, interpolant(t))
        on_step(solver.t, solver.y)
    return solver.y.copy()


@pytest.fixture(scope="module")
def undamped_reference():
    """theta and w_tip of the undamped torque profile on GRID, from DOP853 at rtol 1e-13 over
    the Model Exchange interface, restarted at each step of u (the input events)."""
    plant = ModelExchangePlant(fmu_path("FlexibleLink"), UNDAMPED)
    rows = []

    def record(t, x):
        plant.load(t, x)
        rows.append(plant.outputs(["theta", "w_tip"]))

    x = plant.start
    for t0, t1, u in PIECES:
        plant.set("u", u)
        last = t1 == PIECES[-1][1]
        x = dop853(plant, t0, t1, x, 1e-13, plant.accept, GRID, record)
        if last:
            record(t1, x)
    plant.free()
    assert len(rows) == len(GRID)
    return {"theta": np.array([r[0] for r in rows]), "w_tip": np.array([r[1] for r in rows])}


def undamped_co_simulation(fmu, max_substep):
    """theta and w_tip of the Co-Simulation FMU (RK6, h = 1e-4 s) on the undamped profile."""
    return simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=10.0, output_interval=1e-4,
                        input=torque_profile(), start_values={**UNDAMPED, "max_substep": max_substep},
                        output=["theta", "w_tip"])


@pytest.fixture(scope="module")
def undamped_default_substep():
    """undamped_co_simulation with the default substep (max_substep = 0: 1e-4 s for N = 1)."""
    return undamped_co_simulation(fmu_path("FlexibleLink"), 0.0)


def error_of_range(result, reference, name):
    """max over GRID of |signal - reference| / (max - min of the reference signal)."""
    signal = np.interp(GRID, result["time"], result[name])
    return np.max(np.abs(signal - reference[name])) / np.ptp(reference[name])


def test_the_archive_offers_both_interfaces_and_validates(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []
    md = read_model_description(str(plant_fmu))
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "FlexibleLink"
    assert md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.providesDirectionalDerivative
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["theta", "theta_dot"] + [f"q[{i}]" for i in range(1, 5)] + [f"q_dot[{i}]" for i in range(1, 5)]
    assert md.numberOfContinuousStates == 10 and md.numberOfEventIndicators == 0


def test_cvode_agrees_with_the_co_simulation_fmu_on_a_torque_profile(plant_fmu):
    """theta and w_tip of fmpy's CVode (rtol 1e-10) on the Model Exchange FMU equal the
    Co-Simulation FMU's (RK6, default substep, h = 1e-4 s) to 1e-7 of each signal's range."""
    output = ["theta", "w_tip"]
    cs = simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", stop_time=10.0, output_interval=1e-4,
                      input=torque_profile(), start_values=START, output=output)
    me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      stop_time=10.0, output_interval=1e-3, input=torque_profile(), start_values=START,
                      output=output)
    assert me["time"][-1] == 10.0
    for name in output:
        reference = np.interp(me["time"], cs["time"], cs[name])
        signal_range = cs[name].max() - cs[name].min()
        assert signal_range > 0
        error = np.max(np.abs(me[name] - reference)) / signal_range
        print(f"CVode vs Co-Simulation: {name} {error:.2g} of its range")
        assert error < 1e-7, f"{name}: {error:.3g} of its range {signal_range:.3g}"


def test_the_euler_solver_converges_to_the_co_simulation_fmu_at_first_order(plant_fmu):
    """fmpy's explicit Euler runs the Model Exchange FMU; halving its step halves its error
    (fmpy's Euler takes one step per output interval, so the interval is the step)."""
    output = ["theta", "w_tip"]
    start = {"theta_dot_start": 0.05, "q_start[1]": 1e-5, "u": 1e-3}
    cs = simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", stop_time=0.05, output_interval=1e-5,
                      start_values=start, output=output)
    errors = []
    for step in [2e-6, 1e-6]:
        me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="Euler", step_size=step,
                          stop_time=0.05, output_interval=step, start_values=start, output=output)
        reference = np.interp(me["time"], cs["time"], cs["w_tip"])
        errors.append(np.max(np.abs(me["w_tip"] - reference)) / np.ptp(cs["w_tip"]))
    assert errors[0] < 0.05
    assert 1.7 < errors[0] / errors[1] < 2.3, errors


#: The free undamped plant with a vibrating link: u = tau_d = 0, beta_s = 0, theta_dot(0) = 0.1
#: rad/s and q_1(0) = 1e-4 m (19 % of the energy in the link).
FREE = {"theta_dot_start": 0.1, "q_start[1]": 1e-4}


def energy_drift(energy):
    """max over the samples of |E(t) - E(0)| / E(0), with E = T + U the FMU's output `energy`."""
    energy = np.asarray(energy)
    return np.max(np.abs(energy - energy[0])) / energy[0]


def test_the_free_plant_conserves_energy_under_a_high_order_integrator(plant_fmu):
    """The drift belongs to the solver, not to the FMU: DOP853 at rtol 1e-12 driving the Model
    Exchange interface (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives,
    fmi2CompletedIntegratorStep after every accepted step) keeps T + U of the free undamped
    plant within 1e-8 of its initial value over 10 s, sampled at every accepted step (9.4e-12
    measured, 14 600 steps)."""
    plant = ModelExchangePlant(plant_fmu, FREE)
    energy = [plant.outputs(["energy"])[0]]
    steps = []

    def on_step(t, x):
        plant.accept(t, x)
        energy.append(plant.outputs(["energy"])[0])
        steps.append(t)

    dop853(plant, 0.0, 10.0, plant.start, 1e-12, on_step)
    plant.free()
    assert steps[-1] == 10.0 and len(steps) > 1000
    drift = energy_drift(energy)
    print(f"DOP853 rtol 1e-12: energy drift {drift:.2g} over {len(steps)} steps")
    assert drift < 1e-8, drift


def test_the_energy_drift_of_the_free_plant_under_cvode_is_the_solvers(plant_fmu):
    """The same free plant under fmpy's CVode: its BDF dissipates the 44 Hz vibration, so T + U
    (sampled every 1e-3 s) drifts by the solver's error, below 1e-5 at rtol 1e-10 (3.9e-6
    measured) and more than ten times less at rtol 1e-11 (2.7e-7 measured); the FMU's own
    derivatives conserve it (the DOP853 test above, and fmu-plant/tests/model_exchange.rs)."""
    drifts = []
    for rtol in [1e-10, 1e-11]:
        me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                          stop_time=10.0, output_interval=1e-3, start_values=FREE, output=["energy"])
        drifts.append(energy_drift(me["energy"]))
        print(f"CVode rtol {rtol:g}: energy drift {drifts[-1]:.2g}")
    assert drifts[0] < 1e-5, drifts
    assert drifts[1] < drifts[0] / 10, drifts


def test_the_co_simulation_fmu_is_accurate_undamped(plant_fmu, undamped_reference, undamped_default_substep):
    """The Co-Simulation FMU (RK6, default substep 1e-4 s, h = 1e-4 s) on the undamped torque
    profile against the DOP853 reference: theta to 1e-12 and w_tip to 1e-9 of their ranges
    (1.7e-14 and 2.3e-10 measured). With ten times smaller substeps (max_substep = 1e-5 s) the
    two independent integrators agree to 1e-10 (1.4e-11 measured): the reference is accurate,
    and the default substep's error is the 2.3e-10."""
    runs = {0.0: undamped_default_substep, 1e-5: undamped_co_simulation(plant_fmu, 1e-5)}
    bounds = {0.0: {"theta": 1e-12, "w_tip": 1e-9}, 1e-5: {"theta": 1e-12, "w_tip": 1e-10}}
    for max_substep, bound in bounds.items():
        for name in ["theta", "w_tip"]:
            error = error_of_range(runs[max_substep], undamped_reference, name)
            print(f"Co-Simulation max_substep {max_substep:g} vs DOP853: {name} {error:.2g} of its range")
            assert error < bound[name], (max_substep, name, error)


def test_cvode_undamped_error_is_cvodes_phase_error(plant_fmu, undamped_reference, undamped_default_substep):
    """fmpy's CVode on the undamped torque profile against the DOP853 reference. w_tip's error
    is CVode's phase error of the 44 Hz mode (the Co-Simulation FMU's is 2.3e-10, the test
    above): below 1e-5 of the range at rtol 1e-10 (3.2e-6 measured), then falling with rtol,
    below 1e-7 at rtol 1e-12 (8.3e-8) and 3e-8 at rtol 1e-13 (1.1e-8). From rtol 1e-12 on,
    CVode and the Co-Simulation FMU (default substep) agree undamped to the issue's 1e-7
    (8.3e-8 and 1.1e-8 measured). theta is within 1e-9 at every rtol."""
    output = ["theta", "w_tip"]
    bounds = {1e-10: 1e-5, 1e-12: 1e-7, 1e-13: 3e-8}
    errors = {}
    for rtol, bound in bounds.items():
        me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                          stop_time=10.0, output_interval=1e-3, input=torque_profile(), start_values=UNDAMPED,
                          output=output)
        assert me["time"][-1] == 10.0
        theta_error = error_of_range(me, undamped_reference, "theta")
        errors[rtol] = error_of_range(me, undamped_reference, "w_tip")
        print(f"CVode rtol {rtol:g} vs DOP853: theta {theta_error:.2g}, w_tip {errors[rtol]:.2g} of its range")
        assert theta_error < 1e-9, (rtol, theta_error)
        assert errors[rtol] < bound, (rtol, errors[rtol])
        if rtol <= 1e-12:
            # The comparison itself: CVode against the Co-Simulation FMU, undamped.
            cs = {name: np.interp(GRID, undamped_default_substep["time"], undamped_default_substep[name])
                  for name in output}
            for name in output:
                error = error_of_range(me, cs, name)
                print(f"CVode rtol {rtol:g} vs Co-Simulation: {name} {error:.2g} of its range")
                assert error < 1e-7, (rtol, name, error)
    assert errors[1e-12] < errors[1e-10] / 10, errors
