"""flexlink_cosim.run, list_scenarios, scenario and inspect against the CLI."""

import json
import threading
import time

import numpy as np
import pytest

import flexlink_cosim
from flexlink_cosim import CosimError

from conftest import ROOT, cli, cli_error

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
        flexlink_cosim.run(DEFAULT)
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


def test_the_step_and_stop_overrides_equal_the_clis(tmp_path):
    cli("run", DEFAULT, "--stop", 0.5, "--step", 5e-4, "--out", tmp_path / "cli", check=False)
    flexlink_cosim.run(DEFAULT, stop=0.5, step=5e-4, out=tmp_path / "py")
    assert (tmp_path / "py" / "results.csv").read_bytes() == (tmp_path / "cli" / "results.csv").read_bytes()
    assert verdict(tmp_path / "py" / "verification.json") == verdict(tmp_path / "cli" / "verification.json")
    assert b"\n0.5," in (tmp_path / "py" / "results.csv").read_bytes()
