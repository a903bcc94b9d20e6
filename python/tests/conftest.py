"""Fixtures of the flexlink_cosim tests: the repository, the CLI built by `make runner`, its
outputs to compare with, and local Dask clusters."""

import csv
import math
import os
import pathlib
import re
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNNER = pathlib.Path(os.environ.get("COSIM_RUNNER", ROOT / "target" / "release" / "cosim-runner"))

#: The Monte Carlo box of the sweep tests: tip payload up to the Table 2 load (0.1 rho L), link
#: length up to +10 %, disturbance amplitude around the default.
BOX = {"payload": (0.0, 0.0167), "length": (0.22, 0.242), "d0": (0.0005, 0.002)}
SEED = 7


@pytest.fixture(autouse=True)
def in_repository(monkeypatch):
    """Every test runs in the repository, where the CLI finds dist/ too."""
    monkeypatch.chdir(ROOT)


def cli(*args, check=True, cwd=ROOT):
    """Runs the CLI (in the repository unless told); returns the completed process."""
    if not RUNNER.exists():
        pytest.fail(f"{RUNNER} is missing: run `make runner` first")
    done = subprocess.run(
        [str(RUNNER), *map(str, args)], cwd=cwd, capture_output=True, text=True
    )
    if check and done.returncode != 0:
        pytest.fail(f"cosim-runner {' '.join(map(str, args))}: {done.stderr}")
    return done


def cli_error(*args, code=1, cwd=ROOT):
    """The one-line message the CLI fails with, exit status `code` (without its
    `cosim-runner: ` prefix)."""
    done = cli(*args, check=False, cwd=cwd)
    assert done.returncode == code, done
    line = done.stderr.strip()
    assert "\n" not in line and line.startswith("cosim-runner: "), line
    return line[len("cosim-runner: "):]


def report_without_stamp(path):
    """A report.html without what differs between two runs of the same thing: the command line
    and the date of its provenance, and the git revision the binary was built from (the CLI and
    the extension may be built at different commits). The rest of the provenance stays, the
    time grid included."""
    html = path.read_text()
    stamps = [r"(<dt>command line</dt><dd><code>).*?(</code>)", r"(git revision <code>)[^<]*(</code>)",
              r"(<time>)[^<]*(</time>)"]
    for stamp in stamps:
        html, found = re.subn(stamp, r"\1\2", html, flags=re.S)
        assert found == 1, (path, stamp)
    return html


def cli_sweep(out, *args):
    """The rows `cosim-runner sweep ... --out OUT` writes. It exits 1 when a run fails or a
    check expected to hold fails, after writing them."""
    done = cli("sweep", *args, "--out", out, check=False)
    assert done.returncode in (0, 1) and "summary: " in done.stdout, done
    return read_sweep_csv(out / "sweep.csv")


def read_sweep_csv(path):
    """The rows of a sweep.csv, typed as flexlink_cosim.dask.sweep returns them."""
    ints = {"index", "steps", "checks_held", "checks_total", "unexpected_failures"}
    rows = []
    with open(path, newline="") as f:
        for raw in csv.DictReader(f):
            row = {}
            for key, text in raw.items():
                if key in ints:
                    row[key] = int(text)
                elif key == "reached_within_bound":
                    row[key] = {"true": True, "false": False}[text]
                elif key == "error":
                    row[key] = text or None
                else:
                    row[key] = float(text)
            rows.append(row)
    return rows


def same(a, b):
    """Equal values, NaN equal to NaN, floats bit for bit."""
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    return a == b


def assert_rows_equal(frame, expected):
    """A DataFrame of sweep rows equals the CLI's rows, column by column and bit for bit."""
    got = frame.to_dict("records")
    assert len(got) == len(expected)
    assert list(frame.columns) == list(expected[0])
    for g, e in zip(got, expected):
        g = {k: (None if (k == "error" and not isinstance(v, str)) else v) for k, v in g.items()}
        g = {k: (float(v) if isinstance(e[k], float) else v) for k, v in g.items()}
        differ = {k: (g[k], e[k]) for k in e if not same(g[k], e[k])}
        assert not differ, (e["index"], differ)


@pytest.fixture(scope="session")
def cli_monte_carlo(tmp_path_factory):
    """The rows of `cosim-runner sweep` over the 200-run Monte Carlo of BOX, 1 s each."""
    return cli_sweep(
        tmp_path_factory.mktemp("cli-sweep"),
        "bump-disturbance-fuzzy", "--stop", 1, "--monte-carlo", 200, "--seed", SEED,
        "--payload", "{},{}".format(*BOX["payload"]),
        "--length", "{},{}".format(*BOX["length"]),
        "--d0", "{},{}".format(*BOX["d0"]),
        "--threads", 2,
    )


@pytest.fixture(scope="module")
def client():
    """A local cluster of two single-threaded worker processes, as the issue asks."""
    from distributed import Client, LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, Client(cluster) as c:
        yield c
