"""flexlink_cosim.run_system against the CLI: general systems (any FMUs, any wiring) from a
system JSON file or an SSP archive, on FMUs built here from C (cosim-runner/tests/fixtures/)
and the project's FlexibleLink.fmu."""

import json
import subprocess
import zipfile

import numpy as np
import pytest

import flexlink_cosim
from flexlink_cosim import CosimError

from conftest import ROOT, cli, cli_error, report_without_stamp

FIXTURES = ROOT / "cosim-runner" / "tests" / "fixtures"


def build(work, source, xml, identifier):
    """tests/fixtures/<source> compiled with gcc and packed with <xml> as <identifier>.fmu."""
    library = work / f"{identifier}.so"
    subprocess.run(
        ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC",
         "-fvisibility=hidden", "-O2", "-o", str(library), str(FIXTURES / source)],
        check=True,
    )
    fmu = work / f"{identifier}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(FIXTURES / xml, "modelDescription.xml")
        z.write(library, f"binaries/linux64/{identifier}.so")
    return fmu


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("system")


@pytest.fixture(scope="module")
def loop(work):
    """A system file: two Dahlquist instances in a loop with Real, Integer and Boolean
    connections."""
    fmu = build(work, "dahlquist_fmu.c", "dahlquist.xml", "dahlquist")
    system = {
        "name": "dahlquist-loop",
        "instances": [
            {"name": "a", "fmu": str(fmu), "parameters": {"k": 0.5}},
            {"name": "b", "fmu": str(fmu), "parameters": {"k": 2.0, "x0": -1.0}},
        ],
        "connections": [["a.x", "b.u"], ["b.x", "a.u"], ["a.steps", "b.gain_index"],
                        ["b.positive", "a.hold"]],
        "stop": 3.0,
        "step": 0.01,
    }
    file = work / "loop.json"
    file.write_text(json.dumps(system))
    return file


@pytest.fixture(scope="module")
def pd_system(work):
    """A system file: the C PD controller against FlexibleLink.fmu (instances pd and arm)."""
    fmu = build(work, "pd_fmu.c", "pd.xml", "pd")
    system = {
        "name": "pd-flexible-link",
        "instances": [
            {"name": "pd", "fmu": str(fmu),
             "parameters": {"kp": 2.0, "kd": 0.2, "theta_ref": 0.2}},
            {"name": "arm", "fmu": str(ROOT / "dist" / "FlexibleLink.fmu"),
             "parameters": {"disturbance": 0}},
        ],
        "connections": [["arm.theta", "pd.theta"], ["arm.theta_dot", "pd.theta_dot"],
                        ["pd.u", "arm.u"]],
        "stop": 4, "step": 1e-3, "settle_time": 3,
        "reference": {"from": 0.2, "to": 0.2},
        "bounds": {"torque": 1, "deflection": 0.01, "tracking": 0.01},
    }
    file = work / "pd.json"
    file.write_text(json.dumps(system))
    return file


def csv_rows(path):
    """The header and the rows of a results.csv, as float64."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        return header, np.array([[float(x) for x in line.split(",")] for line in f])


def assert_results_equal(result, csv):
    header, expected = csv_rows(csv)
    assert list(result.results.columns) == header
    got = result.results.to_numpy(dtype=np.float64)
    assert got.shape == expected.shape
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))


def without_provenance(document):
    return {k: v for k, v in document.items() if k != "provenance"}


def test_a_system_file_runs_as_the_cli_runs_it_bit_for_bit(work, loop, tmp_path):
    cli_out = work / "cli-loop"
    done = cli("run", "--config", loop, "--out", cli_out)
    result = flexlink_cosim.run_system(loop, out=tmp_path)
    # The rows it returns and the files it writes are the CLI's.
    assert_results_equal(result, cli_out / "results.csv")
    assert (tmp_path / "results.csv").read_bytes() == (cli_out / "results.csv").read_bytes()
    assert report_without_stamp(tmp_path / "report.html") == report_without_stamp(
        cli_out / "report.html")
    assert not (tmp_path / "verification.json").exists()
    # No FlexibleLink instance: no checks.
    assert result.verification is None
    summary = result.summary
    assert summary["scenario"] == "dahlquist-loop"
    assert summary["steps"] == 300 and len(result.results) == 301
    assert summary["instances"] == ["a", "b"] and summary["order"] == ["a", "b"]
    assert summary["checks_total"] == 0 and summary["unexpected_failures"] == []
    # The CLI's line after the name, but for the time taken.
    printed = done.stdout.splitlines()[-1]
    assert printed.startswith("dahlquist-loop: ")
    assert printed.split(" in ")[0] == "dahlquist-loop: " + summary["line"].split(" in ")[0]
    assert summary["line"].endswith("2 instances, step order a, b")
    assert result.results["a.steps"].iloc[-1] == 300


def test_stop_and_step_override_the_system(loop):
    result = flexlink_cosim.run_system(loop, stop=1.0, step=0.05)
    assert result.summary["steps"] == 20
    assert result.results["time"].iloc[-1] == 1.0


def test_plant_side_checks_of_a_pd_system_are_the_clis(work, pd_system):
    cli_out = work / "cli-pd"
    cli("run", "--config", pd_system, "--out", cli_out)
    result = flexlink_cosim.run_system(pd_system)
    assert_results_equal(result, cli_out / "results.csv")
    expected = json.loads((cli_out / "verification.json").read_text())
    assert without_provenance(result.verification) == without_provenance(expected)
    assert result.verification["provenance"]["plant"]["model_name"] == "FlexibleLink"
    checks = {c["name"]: c for c in result.verification["checks"]}
    not_applicable = sorted(n for n, c in checks.items() if not c["applicable"])
    assert not_applicable == sorted(["lyapunov_decrease", "finite_time_rate", "reaching_time",
                                     "sliding_time", "s_consistency"])
    summary = result.summary
    assert sorted(summary["not_applicable"]) == not_applicable
    assert summary["checks_total"] == len(checks) - len(not_applicable) == 4
    assert summary["checks_held"] == 4 and summary["unexpected_failures"] == []


def test_an_ssp_archive_of_a_system_runs_as_its_file(work, loop):
    archive = work / "loop.ssp"
    cli("export-ssp", loop, "--out", archive)
    from_file = flexlink_cosim.run_system(loop)
    from_archive = flexlink_cosim.run_system(archive)
    assert from_archive.summary["order"] == from_file.summary["order"]
    assert np.array_equal(from_archive.results.to_numpy().view(np.uint64),
                          from_file.results.to_numpy().view(np.uint64))


def test_an_ssp_archive_of_the_default_scenario_runs_as_that_scenario(work):
    archive = work / "default.ssp"
    cli("export-ssp", "bump-disturbance-fuzzy", "--out", archive)
    from_archive = flexlink_cosim.run_system(archive, stop=0.05)
    scenario = flexlink_cosim.run("bump-disturbance-fuzzy", stop=0.05)
    # The two-FMU form runs on the scenario master with every check, bit for bit.
    assert len(from_archive.verification["checks"]) == len(scenario.verification["checks"])
    assert without_provenance(from_archive.verification) == without_provenance(
        scenario.verification)
    assert np.array_equal(from_archive.results.to_numpy().view(np.uint64),
                          scenario.results.to_numpy().view(np.uint64))


def test_errors_are_the_runners_one_line_messages(work, loop, tmp_path):
    bad = json.loads(loop.read_text())
    bad["connections"].append(["a.x", "b.gain_index"])
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(bad))
    expected = cli_error("run", "--config", file, "--out", tmp_path / "out")
    assert "b.gain_index" in expected
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run_system(file, out=tmp_path / "out")
    assert str(raised.value) == expected
    assert not (tmp_path / "out").exists()
    scenario = tmp_path / "scenario.json"
    scenario.write_text(json.dumps(flexlink_cosim.scenario("bump-disturbance-fuzzy")))
    with pytest.raises(CosimError, match="not a general system"):
        flexlink_cosim.run_system(scenario)
    with pytest.raises(CosimError, match="nowhere.ssp"):
        flexlink_cosim.run_system(tmp_path / "nowhere.ssp")


def test_an_output_interval_gives_the_clis_rows_and_files(work, loop, tmp_path):
    # 300 steps of 0.01 s, a row every 7: t0, every 0.07 s, and the last point 3 s.
    cli("run", "--config", loop, "--output-interval", 0.07, "--out", tmp_path / "cli")
    result = flexlink_cosim.run_system(loop, output_interval=0.07, out=tmp_path / "py")
    assert_results_equal(result, tmp_path / "cli" / "results.csv")
    steps = result.results["a.steps"].to_numpy()
    assert list(steps) == list(range(0, 300, 7)) + [300]
    assert result.summary["steps"] == 300
    assert (tmp_path / "py" / "results.csv").read_bytes() == (
        tmp_path / "cli" / "results.csv").read_bytes()
    assert report_without_stamp(tmp_path / "py" / "report.html") == report_without_stamp(
        tmp_path / "cli" / "report.html")
    # The same from the system's SSP archive.
    archive = work / "loop-interval.ssp"
    cli("export-ssp", loop, "--out", archive)
    cli("run", archive, "--output-interval", 0.07, "--out", tmp_path / "cli-ssp")
    from_archive = flexlink_cosim.run_system(archive, output_interval=0.07)
    assert_results_equal(from_archive, tmp_path / "cli-ssp" / "results.csv")


def test_an_output_interval_on_a_scenario_archive_gives_the_clis_rows(work, tmp_path):
    archive = work / "default-interval.ssp"
    cli("export-ssp", "bump-disturbance-fuzzy", "--out", archive)
    cli("run", archive, "--stop", 0.2, "--output-interval", 1.5e-3, "--out", tmp_path / "cli",
        check=False)
    result = flexlink_cosim.run_system(archive, stop=0.2, output_interval=1.5e-3,
                                       out=tmp_path / "py")
    assert_results_equal(result, tmp_path / "cli" / "results.csv")
    assert len(result.results) == 1 + 2000 // 15 + 1
    assert (tmp_path / "py" / "results.csv").read_bytes() == (
        tmp_path / "cli" / "results.csv").read_bytes()
    expected = json.loads((tmp_path / "cli" / "verification.json").read_text())
    assert without_provenance(result.verification) == without_provenance(expected)


@pytest.mark.parametrize("interval", [0.015, 0.0, float("inf")], ids=["not-whole", "zero", "infinite"])
def test_a_bad_output_interval_raises_the_clis_message(loop, tmp_path, interval):
    expected = cli_error("run", "--config", loop, f"--output-interval={interval}",
                         "--out", tmp_path / "cli")
    assert expected.startswith('system "dahlquist-loop": output_interval: ')
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run_system(loop, output_interval=interval, out=tmp_path / "py")
    assert str(raised.value) == expected
    assert not (tmp_path / "py").exists()
