"""tests/compare/compare_results.py (behind `make compare-results`) on synthetic verify folders:
what it accepts, what it reports, and what no tolerance accepts."""

import json
import pathlib
import subprocess
import sys

SCRIPT = pathlib.Path(__file__).resolve().parent / "compare" / "compare_results.py"

CSV = "time,plant.theta,controller.u\n0,0.01,0.5\n0.0001,0.0100001,0.25\n0.0002,0.0100002,-0.125\n"


def verification(**changes) -> dict:
    document = {
        "schema": "cosim-runner/verification/1",
        "scenario": "s",
        "summary": {"checks": 1, "held": 1, "failed": 0, "as_expected": True},
        "checks": [
            {
                "name": "lyapunov_decrease",
                "expected_to_hold": True,
                "held": True,
                "figures": {"max_margin": -0.5, "never": None},
            }
        ],
        "figures": {"max_abs_u": 0.5},
        "provenance": {
            "command_line": ["/a/cosim-runner", "verify"],
            "git_revision": "abc1234",
            "date": "2026-12-21T20:00:00Z",
            "plant": {"path": "/a/FlexibleLink.fmu", "guid": "{1}"},
            "step": 0.0001,
        },
    }
    for path, value in changes.items():
        *parents, last = path.split("__")
        node = document
        for p in parents:
            node = node[int(p)] if p.isdigit() else node[p]
        node[last] = value
    return document


def folder(root: pathlib.Path, name: str, scenarios: dict) -> pathlib.Path:
    out = root / name
    for scenario, (csv, document) in scenarios.items():
        (out / scenario).mkdir(parents=True)
        (out / scenario / "results.csv").write_text(csv)
        (out / scenario / "verification.json").write_text(json.dumps(document))
    return out


def compare(ref: pathlib.Path, new: pathlib.Path, *flags: str) -> tuple[int, str, str]:
    done = subprocess.run(
        [sys.executable, SCRIPT, "dirs", ref, new, *flags], capture_output=True, text=True
    )
    return done.returncode, done.stdout, done.stderr


def test_identical_folders_are_byte_identical(tmp_path):
    files = {"a": (CSV, verification()), "b": (CSV, verification())}
    code, out, err = compare(folder(tmp_path, "ref", files), folder(tmp_path, "new", files))
    assert code == 0, out + err
    assert out.count("byte-identical") == 4, out
    assert "4 files of 2 scenarios compared: every file within the tolerance 0" in out


def test_provenance_is_excluded_and_the_time_grid_is_not(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification())})
    moved = verification(
        provenance__date="2027-01-01T00:00:00Z",
        provenance__git_revision="def5678",
        provenance__command_line=["/b/cosim-runner"],
        provenance__plant={"path": "/b/x.fmu", "guid": "{2}"},
    )
    code, out, _ = compare(ref, folder(tmp_path, "new", {"a": (CSV, moved)}))
    assert code == 0, out
    assert "a/verification.json: equal values, not byte-identical (provenance excluded)" in out
    stepped = verification(provenance__step=0.001)
    code, out, _ = compare(ref, folder(tmp_path, "stepped", {"a": (CSV, stepped)}))
    assert code == 1, out
    assert "provenance.step" in out and "BEYOND" in out


def test_a_changed_value_is_reported_by_column_and_judged_by_the_tolerance(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification())})
    changed = CSV.replace("0.0100002", "0.0100002000000001")
    new = folder(tmp_path, "new", {"a": (changed, verification())})
    code, out, _ = compare(ref, new)
    assert code == 1, out
    line = next(l for l in out.splitlines() if l.startswith("a/results.csv"))
    assert "plant.theta" in line and "row 3, time = 0.0002" in line, line
    assert "controller.u" not in line, line
    relative = float(line.split("largest relative difference ")[1].split(",")[0])
    assert 5e-15 < relative < 2e-14, line
    code, out, _ = compare(ref, new, "--tolerance", "1e-12")
    assert code == 0, out
    assert "within the tolerance 1e-12" in out


def test_the_same_numbers_written_differently_are_equal(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification())})
    new = folder(tmp_path, "new", {"a": (CSV.replace("0.5", "5e-1"), verification())})
    code, out, _ = compare(ref, new)
    assert code == 0, out
    assert "a/results.csv: equal values, not byte-identical" in out


def test_no_tolerance_accepts_a_changed_verdict_a_shorter_run_or_a_missing_scenario(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification()), "b": (CSV, verification())})
    flipped = verification(checks__0__held=False)
    shorter = CSV.rsplit("0.0002", 1)[0]
    new = folder(tmp_path, "new", {"a": (shorter, flipped)})
    code, out, _ = compare(ref, new, "--tolerance", "1")
    assert code == 1, out
    assert "b: DIFFERS: only in the reference output" in out
    assert "checks.lyapunov_decrease.held: True vs False" in out
    assert "the reference file has more than 2 rows" in out


def test_a_figure_that_became_non_finite_is_a_difference(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification())})
    new = folder(tmp_path, "new", {"a": (CSV, verification(figures={"max_abs_u": None}))})
    code, out, _ = compare(ref, new, "--tolerance", "1")
    assert code == 1, out
    assert "figures.max_abs_u: 0.5 vs None" in out


def test_bad_input_is_refused_with_one_line(tmp_path):
    ref = folder(tmp_path, "ref", {"a": (CSV, verification())})
    code, out, err = compare(ref, tmp_path / "missing")
    assert code == 2 and err.strip().count("\n") == 0, err
    assert "missing: no such folder" in err
    code, _, err = compare(ref, ref, "--tolerance", "-1")
    assert code == 2 and "--tolerance -1.0: not a finite number >= 0" in err, err
    refused = subprocess.run(
        [sys.executable, SCRIPT, "rev", "no-such-revision-xyz"],
        capture_output=True,
        text=True,
        cwd=SCRIPT.parent,
    )
    assert refused.returncode == 2, refused.stderr
    assert "REF=no-such-revision-xyz: not a git revision of" in refused.stderr
