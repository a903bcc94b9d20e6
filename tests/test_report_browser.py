"""The runner's HTML report opens in headless Chromium without errors and shows every plot (issue 4)."""

import pathlib
import re
import shutil
import subprocess

import pytest

from conftest import ROOT

RUNNER = ROOT / "target" / "release" / "cosim-runner"
# Plots the report must contain (figure captions start with these words).
PLOTS = [
    "hub angle theta",
    "tracking error",
    "hub rate theta_dot",
    "tip deflection",
    "hub torque u",
    "sliding variable s",
    "lyapunov function v on a log scale",
    "exponents p",
]
CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


def chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.fail("chromium is not installed (.ci/run installs Debian's chromium)")
    return path


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> pathlib.Path:
    if not RUNNER.exists():
        pytest.fail(f"{RUNNER} is missing: run `make runner` first")
    out = tmp_path_factory.mktemp("out")
    subprocess.run(
        [str(RUNNER), "run", "bump-disturbance-fuzzy", "--out", str(out)],
        check=True,
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    return out / "report.html"


def test_report_loads_in_chromium_and_contains_every_plot(report, tmp_path):
    profile = tmp_path / "profile"
    result = subprocess.run(
        [chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--dump-dom", report.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    dom = result.stdout
    assert "Uncaught" not in result.stderr
    svgs = re.findall(r"<svg\b", dom)
    assert len(svgs) >= len(PLOTS), f"{len(svgs)} <svg> elements in the rendered DOM"
    captions = [c.lower() for c in re.findall(r"<figcaption[^>]*>(.*?)</figcaption>", dom, re.S)]
    for plot in PLOTS:
        assert any(plot.lower() in c for c in captions), f"no plot captioned {plot!r}: {captions}"
    # Self-contained: nothing is fetched from anywhere.
    assert not re.search(r"""(src|href)=["']https?://""", dom)


def test_report_renders_to_a_nonblank_screenshot(report, tmp_path):
    screenshot = tmp_path / "report.png"
    subprocess.run(
        [
            chromium(),
            *CHROMIUM_FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=1280,2400",
            f"--screenshot={screenshot}",
            report.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    # A blank page compresses to a few kB; plots and tables do not.
    assert screenshot.stat().st_size > 50_000
