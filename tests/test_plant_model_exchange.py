"""FlexibleLink as a Model Exchange FMU in fmpy's own solvers (issue 17), against the
Co-Simulation FMU of the same archive."""

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

#: A 10 s torque profile: u steps at 0, 1, 3 and 5 s (input events for Model Exchange, held over
#: each communication step in Co-Simulation) and the built-in disturbance profile with d0 = 2e-3
#: N m, smooth and evaluated at fmi2SetTime resp. every integrator stage. A little structural
#: damping (beta_s = 5e-4 s, 7 % of critical for the first mode) lets the vibration that the
#: steps excite decay as in any real link, so that the comparison measures the solvers and not
#: the phase drift of an undamped 44 Hz oscillation over 440 periods.
PROFILE_TIMES = [0.0, 1.0, 1.0, 3.0, 3.0, 5.0, 5.0, 10.0]
PROFILE_U = [2e-3, 2e-3, -2e-3, -2e-3, 1e-3, 1e-3, 0.0, 0.0]
START = {"disturbance": 1, "d0": 2e-3, "beta_s": 5e-4}


def torque_profile():
    signals = np.zeros(len(PROFILE_TIMES), dtype=[("time", np.float64), ("u", np.float64), ("tau_d", np.float64)])
    signals["time"] = PROFILE_TIMES
    signals["u"] = PROFILE_U
    return signals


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


def test_the_energy_drift_of_the_free_plant_under_cvode_is_the_solvers(plant_fmu):
    """u = tau_d = 0, beta_s = 0, a vibrating arm (q_1(0) = 1e-4 m, 19 % of the energy in the
    link): CVode's BDF dissipates the 44 Hz vibration, and the drift of T + U over 10 s is the
    solver's, not the FMU's: below 1e-5 at rtol 1e-10 (3.9e-6 measured), more than ten times
    smaller at rtol 1e-11 (2.7e-7 measured). The FMU's own derivatives conserve the energy
    exactly (fmu-plant/tests/model_exchange.rs)."""
    start = {"theta_dot_start": 0.1, "q_start[1]": 1e-4}
    drifts = []
    for rtol in [1e-10, 1e-11]:
        me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol,
                          stop_time=10.0, output_interval=1e-3, start_values=start, output=["energy"])
        energy = me["energy"]
        drifts.append(np.max(np.abs(energy - energy[0])) / energy[0])
        print(f"CVode rtol {rtol:g}: energy drift {drifts[-1]:.2g}")
    assert drifts[0] < 1e-5, drifts
    assert drifts[1] < drifts[0] / 10, drifts
