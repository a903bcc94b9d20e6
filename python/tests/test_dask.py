"""flexlink_cosim.dask.sweep on a LocalCluster against `cosim-runner sweep`."""

import json
import os
import signal

import pytest
from distributed import Client, LocalCluster

import flexlink_cosim
from flexlink_cosim import CosimError, Grid, MonteCarlo
from flexlink_cosim.dask import sweep

from conftest import BOX, ROOT, SEED, assert_rows_equal, cli_error, cli_sweep

DEFAULT = "bump-disturbance-fuzzy"


def pairs_per_worker(client):
    from flexlink_cosim import dask as module

    return client.run(lambda: len(module._PAIRS))


def test_a_200_run_monte_carlo_gives_the_clis_rows(client, cli_monte_carlo):
    frame = sweep(client, DEFAULT, MonteCarlo(200, seed=SEED, **BOX), stop=1.0)
    assert_rows_equal(frame, cli_monte_carlo)
    assert frame["error"].isna().all()
    assert frame["steps"].eq(10_000).all()
    # Each worker process opened one FMU pair and reused it for all its runs.
    assert sorted(pairs_per_worker(client).values()) == [1, 1]


def test_a_grid_gives_the_clis_rows(client, tmp_path):
    grid = Grid(payload=[0.0, 0.0167], length=[0.22, 0.242], stiffness=[2.69, 3.0], damping=[0, 1e-4])
    expected = cli_sweep(
        tmp_path, DEFAULT, "--stop", 0.5, "--step", 2e-4, "--payload", "0,0.0167",
        "--length", "0.22,0.242", "--stiffness", "2.69,3", "--damping", "0,1e-4",
    )
    frame = sweep(client, DEFAULT, grid, stop=0.5, step=2e-4, batch_size=3, progress=False)
    assert len(frame) == 16 and frame["steps"].eq(2500).all()
    assert_rows_equal(frame, expected)


def test_a_monte_carlo_over_stiffness_and_damping_gives_the_clis_rows(client, tmp_path):
    study = MonteCarlo(20, seed=3, length=(0.22, 0.242), stiffness=(2.4, 3.0), damping=(0, 2e-4))
    expected = cli_sweep(
        tmp_path, DEFAULT, "--stop", 0.5, "--monte-carlo", 20, "--seed", 3,
        "--length", "0.22,0.242", "--stiffness", "2.4,3", "--damping", "0,2e-4",
    )
    assert_rows_equal(sweep(client, DEFAULT, study, stop=0.5, progress=False), expected)


def test_the_variations_are_the_clis(cli_monte_carlo):
    drawn = MonteCarlo(200, seed=SEED, **BOX).variations()
    names = ("payload", "length", "d0", "stiffness", "damping")
    assert drawn == [tuple(r[n] for n in names) for r in cli_monte_carlo]
    assert MonteCarlo(5, seed=SEED + 1, **BOX).variations() != drawn[:5]


def test_a_run_that_fails_is_a_row_with_the_clis_error(client, tmp_path):
    # The paper's law with its robust gain diverges at once; without the expectation the
    # divergence is the run's error.
    scenario = flexlink_cosim.scenario("paper-bump-rho-xi-25963")
    scenario["expect_divergence"] = False
    scenario["stop"] = 0.01
    file = tmp_path / "diverges.json"
    file.write_text(json.dumps(scenario))
    # The workers get absolute FMU paths, which the error names.
    fmus = {"plant": ROOT / "dist" / "FlexibleLink.fmu", "controller": ROOT / "dist" / "FuzzyTSMC.fmu"}
    expected = cli_sweep(
        tmp_path, "--config", file, "--plant", fmus["plant"], "--controller", fmus["controller"]
    )
    assert expected[0]["error"], expected
    frame = sweep(client, scenario, Grid(), progress=False, **fmus)
    assert_rows_equal(frame, expected)


def test_an_unknown_variable_raises_the_runners_message(client, tmp_path):
    scenario = flexlink_cosim.scenario(DEFAULT)
    scenario["stop"] = 0.01
    scenario["plant"]["parameters"]["no_such_parameter"] = 1.0
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(scenario))
    expected = cli_error("sweep", "--config", file, "--out", tmp_path, code=2)
    assert "no_such_parameter" in expected
    with pytest.raises(CosimError) as raised:
        sweep(client, file, Grid(), progress=False)
    assert str(raised.value) == expected


def test_a_missing_fmu_raises_the_runners_message(client, tmp_path):
    missing = tmp_path / "FlexibleLink.fmu"
    expected = cli_error("sweep", DEFAULT, "--stop", 0.01, "--plant", missing, "--out", tmp_path)
    with pytest.raises(CosimError) as raised:
        sweep(client, DEFAULT, Grid(), plant=missing, stop=0.01, progress=False)
    assert str(raised.value) == expected


def test_bad_variations_raise_the_runners_message(client):
    with pytest.raises(CosimError, match="^sweep: payload: expected `min,max` with min <= max"):
        sweep(client, DEFAULT, MonteCarlo(3, payload=(1.0, 0.0)), progress=False)
    with pytest.raises(CosimError, match="^sweep: no runs"):
        sweep(client, DEFAULT, Grid(payload=[]), progress=False)
    with pytest.raises(CosimError) as raised:
        sweep(client, DEFAULT, Grid(), stop=-1.0, progress=False)
    assert str(raised.value) == cli_error("sweep", DEFAULT, "--stop=-1", code=2)
    # A plant that is not an arm is refused before any run, with the CLI's message.
    with pytest.raises(CosimError) as raised:
        sweep(client, DEFAULT, Grid(stiffness=[2.69, 0.0]), stop=0.01, progress=False)
    expected = cli_error("sweep", DEFAULT, "--stop", 0.01, "--stiffness", "2.69,0", code=2)
    assert str(raised.value) == expected and expected.startswith("sweep: run 1 (")


def test_a_worker_killed_mid_sweep_is_retried(cli_monte_carlo):
    runs = 60
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, Client(cluster) as client:
        before = client.run(os.getpid)
        address, victim = sorted(before.items())[0]
        seen = []
        in_flight = []

        def kill_after_five(row):
            seen.append(row["index"])
            if len(seen) >= 5 and not in_flight:
                # Kill the victim while the scheduler has given it runs: they are lost with it,
                # so Dask must run them again.
                held = client.processing(workers=[address])[address]
                if held:
                    in_flight.extend(held)
                    os.kill(victim, signal.SIGKILL)

        frame = sweep(
            client, DEFAULT, MonteCarlo(runs, seed=SEED, **BOX), stop=1.0,
            progress=False, on_row=kill_after_five,
        )
        client.wait_for_workers(2, timeout=60)
        after = client.run(os.getpid)
    assert victim not in after.values()
    assert in_flight, "the victim never held a run, so it was not killed"
    assert len(seen) == runs
    # Complete and correct: the first 60 draws of the same seed are the CLI's first 60 rows.
    assert_rows_equal(frame, cli_monte_carlo[:runs])


def test_a_sweep_too_large_to_hold_raises_the_clis_message_before_any_variation_is_made():
    # 10^9 runs would take 40 GB of variations: refused at once (the interpreter survives).
    expected = cli_error("sweep", "--monte-carlo", "1000000000", code=2)
    with pytest.raises(CosimError) as raised:
        MonteCarlo(1_000_000_000, seed=SEED).variations()
    assert str(raised.value) == expected
    values = [0.2 + i * 1e-5 for i in range(1000)]
    with pytest.raises(CosimError) as raised:
        Grid(payload=values, length=values, d0=values).variations()
    assert str(raised.value) == "sweep: 1000000000 runs are more than 1000000"
