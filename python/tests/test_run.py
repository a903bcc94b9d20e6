"""flexlink_cosim.run, list_scenarios, scenario and inspect against the CLI."""

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import flexlink_cosim
from flexlink_cosim import CosimError

from conftest import ROOT, cli, cli_error, report_without_stamp

DEFAULT = "bump-disturbance-fuzzy"


@pytest.fixture(scope="module")
def cli_default(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli-run")
    cli("run", DEFAULT, "--out", out)
    return out


def without_provenance(verification):
    """A verification dict without its provenance (the date differs between runs)."""
    return {k: v for k, v in verification.items() if k != "provenance"}


def verdict(path):
    """verification.json without its provenance, which names the command line and the date
    and so differs between any two runs."""
    document = json.loads(path.read_text())
    provenance = document.pop("provenance")
    assert provenance["plant"]["guid"] and provenance["controller"]["guid"], provenance
    return document


def test_default_run_equals_the_cli_bit_for_bit(cli_default, tmp_path):
    result = flexlink_cosim.run(DEFAULT, out=tmp_path)
    # The files it writes are the CLI's, byte for byte (the provenance names the command) ...
    assert (tmp_path / "results.csv").read_bytes() == (cli_default / "results.csv").read_bytes()
    assert verdict(tmp_path / "verification.json") == verdict(cli_default / "verification.json")
    # The report too (plots from the same kept rows), but for the command line and the date.
    assert report_without_stamp(tmp_path / "report.html") == report_without_stamp(
        cli_default / "report.html")
    # ... and so are the objects it returns.
    returned = dict(result.verification)
    assert "provenance" in returned
    returned.pop("provenance")
    assert returned == verdict(cli_default / "verification.json")
    with open(cli_default / "results.csv") as f:
        header = f.readline().strip().split(",")
        expected = np.array([[float(x) for x in line.split(",")] for line in f])
    results = result.results
    assert list(results.columns) == header
    got = results.to_numpy(dtype=np.float64)
    assert got.shape == expected.shape == (100001, len(header))
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))
    # The figures of the README's table.
    figures = result.verification["figures"]
    summary = result.summary
    assert summary["scenario"] == DEFAULT
    assert summary["steps"] == 100000
    assert summary["checks_held"] == summary["checks_total"] == len(result.verification["checks"])
    assert summary["unexpected_failures"] == []
    for name in ("max_abs_e_after_settle", "reaching_time", "reaching_time_bound"):
        assert summary[name] == figures[name]
    assert round(figures["reaching_time"], 4) == 0.0414
    assert f"{figures['max_abs_e_after_settle']:.2e}" == "4.70e-06"


def test_results_are_a_structured_array_without_pandas(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "pandas", None)
    result = flexlink_cosim.run(DEFAULT, stop=0.01)
    assert isinstance(result.results, np.ndarray)
    assert result.results.dtype.names[:2] == ("time", "plant.theta")
    assert len(result.results) == 101
    assert result.results["time"][-1] == pytest.approx(0.01)


def test_a_dict_a_file_and_a_name_are_the_same_scenario(tmp_path):
    scenario = flexlink_cosim.scenario(DEFAULT)
    scenario["stop"] = 0.05
    file = tmp_path / "s.json"
    file.write_text(json.dumps(scenario))
    by_name = flexlink_cosim.run(DEFAULT, stop=0.05)
    for other in (flexlink_cosim.run(scenario), flexlink_cosim.run(file), flexlink_cosim.run(str(file))):
        assert without_provenance(other.verification) == without_provenance(by_name.verification)
        assert np.array_equal(other.results.to_numpy(), by_name.results.to_numpy())


def write(tmp_path, change):
    scenario = flexlink_cosim.scenario(DEFAULT)
    change(scenario)
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(scenario))
    return file


def unknown_variable(s):
    s["plant"]["parameters"]["no_such_parameter"] = 1.0


def bad_step(s):
    s["step"] = 3e-4


@pytest.mark.parametrize("change", [unknown_variable, bad_step], ids=["unknown-variable", "bad-step"])
def test_a_bad_scenario_raises_the_runners_message(tmp_path, change):
    file = write(tmp_path, change)
    expected = cli_error("run", "--config", file, "--out", tmp_path / "out")
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(file, out=tmp_path / "out")
    assert str(raised.value) == expected
    assert not (tmp_path / "out").exists()  # a run that fails writes nothing


def test_a_missing_fmu_raises_the_runners_message(tmp_path):
    missing = tmp_path / "nowhere" / "FlexibleLink.fmu"
    expected = cli_error("run", DEFAULT, "--plant", missing)
    assert str(missing) in expected
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(DEFAULT, plant=missing)
    assert str(raised.value) == expected


def test_an_unknown_builtin_and_a_bad_stop_raise_the_runners_message():
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run("no-such-scenario")
    assert str(raised.value) == cli_error("run", "no-such-scenario")
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(DEFAULT, stop=-1.0)
    assert str(raised.value) == cli_error("run", DEFAULT, "--stop=-1")


def test_the_fmu_folder_comes_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("FLEXLINK_FMU_DIR", str(tmp_path))
    assert flexlink_cosim.fmu_dir() == tmp_path
    with pytest.raises(CosimError, match=str(tmp_path / "FlexibleLink.fmu")):
        flexlink_cosim.run(DEFAULT, stop=0.01)
    monkeypatch.setenv("FLEXLINK_FMU_DIR", str(ROOT / "dist"))
    assert flexlink_cosim.run(DEFAULT, stop=0.01).summary["steps"] == 100


def test_without_fmus_the_runner_says_how_to_build_them(monkeypatch, tmp_path):
    monkeypatch.delenv("FLEXLINK_FMU_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    assert flexlink_cosim.fmu_dir() is None
    expected = cli_error("run", DEFAULT, cwd=tmp_path)
    assert "make fmus" in expected
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(DEFAULT)
    assert str(raised.value) == expected


def test_the_fmus_are_found_from_a_subfolder(monkeypatch):
    monkeypatch.delenv("FLEXLINK_FMU_DIR", raising=False)
    monkeypatch.chdir(ROOT / "python" / "tests")
    assert flexlink_cosim.fmu_dir() == ROOT / "dist"
    assert flexlink_cosim.run(DEFAULT, stop=0.01).summary["steps"] == 100


def test_the_gil_is_released_while_stepping():
    """A Python thread that ticks every millisecond keeps ticking during a run: with the GIL
    held while stepping, it would stop for the whole native part of the call."""
    stamps = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.001)

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        time.sleep(0.05)
        started = time.perf_counter()
        flexlink_cosim.run(DEFAULT, step=5e-5)  # 200 000 steps, about 0.2 s
        ended = time.perf_counter()
    finally:
        done.set()
        ticker.join()
    during = [started] + [t for t in stamps if started < t < ended] + [ended]
    longest_pause = max(b - a for a, b in zip(during, during[1:]))
    assert ended - started > 0.1
    assert longest_pause < (ended - started) / 3, (longest_pause, ended - started)


def test_list_and_inspect_match_the_cli():
    listed = flexlink_cosim.list_scenarios()
    lines = cli("list").stdout.splitlines()
    names = [line.split(" ")[0] for line in lines if not line.startswith(" ")]
    assert [s["name"] for s in listed] == names
    assert [s["name"] for s in listed if s["default"]] == [DEFAULT]
    fmu = ROOT / "dist" / "FlexibleLink.fmu"
    info = flexlink_cosim.inspect(fmu)
    printed = cli("inspect", fmu).stdout
    assert printed.startswith(f"model: {info['model_name']} (FMI {info['fmi_version']}, GUID {info['guid']})")
    assert f"variables ({len(info['variables'])}):" in printed
    for v in info["variables"]:
        assert f" {v['name']} " in printed
    assert info["co_simulation"]["canGetAndSetFMUstate"] is True
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.inspect(ROOT / "missing.fmu")
    assert str(raised.value) == cli_error("inspect", ROOT / "missing.fmu")


def test_stability_equals_the_cli():
    for step in (1e-4, 1e-3):
        printed = cli("stability", DEFAULT, "--step", step, "--json", check=False)
        assert flexlink_cosim.stability(DEFAULT, step=step) == json.loads(printed.stdout)
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.stability(DEFAULT, step=3e-4)
    assert str(raised.value) == cli_error("stability", DEFAULT, "--step", "3e-4")


def test_the_returned_verification_is_the_written_file_with_its_provenance(tmp_path):
    # One text, rendered once: the file's date and command line are the returned ones.
    result = flexlink_cosim.run(DEFAULT, stop=0.2, out=tmp_path)
    written = json.loads((tmp_path / "verification.json").read_text())
    assert "provenance" in written
    assert dict(result.verification) == written


def test_the_step_and_stop_overrides_equal_the_clis(tmp_path):
    cli("run", DEFAULT, "--stop", 0.5, "--step", 5e-4, "--out", tmp_path / "cli", check=False)
    flexlink_cosim.run(DEFAULT, stop=0.5, step=5e-4, out=tmp_path / "py")
    assert (tmp_path / "py" / "results.csv").read_bytes() == (tmp_path / "cli" / "results.csv").read_bytes()
    assert verdict(tmp_path / "py" / "verification.json") == verdict(tmp_path / "cli" / "verification.json")
    assert b"\n0.5," in (tmp_path / "py" / "results.csv").read_bytes()


def csv_rows(path):
    """The header and the rows of a results.csv, as float64."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        return header, np.array([[float(x) for x in line.split(",")] for line in f])


def test_an_output_interval_gives_the_clis_rows_and_files(tmp_path):
    # 5005 steps of 1e-4 s, a row every 10: t0, every 1e-3 s, and the last point 0.5005 s.
    cli("run", DEFAULT, "--stop", 0.5005, "--output-interval", 1e-3, "--out", tmp_path / "cli",
        check=False)
    result = flexlink_cosim.run(DEFAULT, stop=0.5005, output_interval=1e-3, out=tmp_path / "py")
    header, expected = csv_rows(tmp_path / "cli" / "results.csv")
    assert expected.shape == (502, len(header))
    assert list(result.results.columns) == header
    got = result.results.to_numpy(dtype=np.float64)
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))
    time_column = result.results["time"].to_numpy()
    assert np.array_equal(time_column[:-1], np.arange(501) * 10 * 1e-4)
    assert time_column[-1] == 5005 * 1e-4
    # Every check still sees every point.
    assert result.summary["steps"] == 5005
    assert result.verification["figures"]["samples"] == 5006
    assert (tmp_path / "py" / "results.csv").read_bytes() == (
        tmp_path / "cli" / "results.csv").read_bytes()
    assert verdict(tmp_path / "py" / "verification.json") == verdict(tmp_path / "cli" / "verification.json")
    assert report_without_stamp(tmp_path / "py" / "report.html") == report_without_stamp(
        tmp_path / "cli" / "report.html")
    assert "a row every 0.001 s" in (tmp_path / "py" / "report.html").read_text()


@pytest.mark.parametrize("interval", [1.5e-4, 0.0, -1e-3, float("inf"), float("nan")],
                         ids=["not-whole", "zero", "negative", "infinite", "nan"])
def test_a_bad_output_interval_raises_the_clis_message(tmp_path, interval):
    expected = cli_error("run", DEFAULT, f"--output-interval={interval}", "--out", tmp_path / "cli")
    assert "output_interval" in expected
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(DEFAULT, output_interval=interval, out=tmp_path / "py")
    assert str(raised.value) == expected
    assert not (tmp_path / "py").exists()


def buffer_of(array):
    """The object at the end of an array's chain of bases: what owns its memory."""
    while isinstance(array, np.ndarray):
        array = array.base
    return array


def test_the_rows_are_a_view_of_one_buffer(monkeypatch):
    """numpy takes the rows the run recorded into its one flat buffer without a copy: the
    array, and each column of the DataFrame, are views of that buffer."""
    frame = flexlink_cosim.run(DEFAULT, stop=0.01).results
    columns = [frame[name].to_numpy() for name in ("time", "plant.theta")]
    for column in columns:
        assert isinstance(buffer_of(column), flexlink_cosim._native.RowBuffer)
    assert buffer_of(columns[0]) is buffer_of(columns[1])
    assert len(buffer_of(columns[0])) == frame.shape[0] * frame.shape[1] == 101 * frame.shape[1]
    monkeypatch.setitem(sys.modules, "pandas", None)
    array = flexlink_cosim.run(DEFAULT, stop=0.01).results
    assert not array.flags.owndata and array.flags.writeable
    assert isinstance(buffer_of(array), flexlink_cosim._native.RowBuffer)
    # Written through the view and read back: the memory is the buffer's, and stays alive
    # with the array.
    array["time"][0] = 42.0
    assert np.asarray(buffer_of(array))[0] == 42.0


def peak_rss_bytes(code):
    """The peak resident memory of a fresh Python running `code` (the child's own figure from
    wait4)."""
    process = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT)
    _, status, usage = os.wait4(process.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, code
    return usage.ru_maxrss * 1024


def test_a_long_run_holds_its_rows_once():
    """One million rows of 23 columns are 184 MB of values: the run's peak memory grows by
    about that, not by the rows once per row vector, once as bytes and once more as a
    DataFrame (about 2.9 times that before)."""
    run = "import flexlink_cosim as fc, pandas; r = fc.run('{}', stop={}, step=1e-5); print(r.results.shape)"
    baseline = peak_rss_bytes(run.format(DEFAULT, 0.01))
    peak = peak_rss_bytes(run.format(DEFAULT, 10))
    values = 1_000_001 * 23 * 8
    assert peak - baseline < 1.25 * values, (peak, baseline, values)


DIVERGING = "paper-bump-rho-xi-25963"


def test_a_run_cut_short_gives_the_clis_rows_and_files(tmp_path):
    """A loop that diverges within a few steps, as its scenario expects: the run records fewer
    rows than it announced, and they are the CLI's."""
    cli("run", DIVERGING, "--out", tmp_path / "cli")
    result = flexlink_cosim.run(DIVERGING, out=tmp_path / "py")
    assert result.summary["divergence"] and result.summary["steps"] < 10
    header, expected = csv_rows(tmp_path / "cli" / "results.csv")
    assert len(expected) == result.summary["steps"] + 1
    got = result.results.to_numpy(dtype=np.float64)
    assert np.array_equal(got.view(np.uint64), expected.view(np.uint64))
    assert (tmp_path / "py" / "results.csv").read_bytes() == (
        tmp_path / "cli" / "results.csv").read_bytes()
    assert report_without_stamp(tmp_path / "py" / "report.html") == report_without_stamp(
        tmp_path / "cli" / "report.html")


def test_a_run_failing_after_its_first_rows_leaves_nothing(tmp_path):
    """The same loop, its divergence not expected: the run fails after recording (and
    streaming) its first rows; the error is the CLI's and neither the folder nor a partial
    results.csv is left."""
    scenario = flexlink_cosim.scenario(DIVERGING)
    scenario["expect_divergence"] = False
    file = tmp_path / "diverging.json"
    file.write_text(json.dumps(scenario))
    expected = cli_error("run", "--config", file, "--out", tmp_path / "cli" / "run")
    assert "fmi2Discard" in expected
    assert not (tmp_path / "cli").exists()
    with pytest.raises(CosimError) as raised:
        flexlink_cosim.run(scenario, out=tmp_path / "py" / "run")
    assert str(raised.value) == expected
    assert not (tmp_path / "py").exists()
