"""The runner's HTML reports open in headless Chromium without errors (issues 4 and 14): the run
report shows every plot, its log-scale plots and a provenance block naming both FMUs' GUIDs; the
paper comparison page of `verify` shows the paper's figures with their log-scale plots."""

import json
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
    "tracking error |e|",
    "hub rate theta_dot",
    "tip deflection",
    "hub torque u",
    "sliding variable |s|",
    "lyapunov function v on a log scale",
    "phase portrait",
    "exponents p",
]
# The report's plots on a log axis, by their data-plot key.
LOG_PLOTS = ["abs-e", "abs-s", "abs-w-tip", "v"]
# The paper page's log-scale panels: figures 7, 10, 13 and 16, a) and b), for both laws.
PAPER_LOG_PLOTS = [
    f"{law}-fig{number}{case}-{quantity}"
    for law in ["collocated", "tip-rate"]
    for number, quantity in [(7, "abs-e"), (10, "abs-w-tip"), (13, "abs-e"), (16, "abs-w-tip")]
    for case in "ab"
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


@pytest.fixture(scope="module")
def paper(tmp_path_factory) -> pathlib.Path:
    """The paper comparison page of `verify`, over runs shortened to 2 s to keep the test fast."""
    if not RUNNER.exists():
        pytest.fail(f"{RUNNER} is missing: run `make runner` first")
    out = tmp_path_factory.mktemp("verify") / "out"
    # The exit code says whether every expected check held; over 2 s that is not the point.
    subprocess.run(
        [str(RUNNER), "verify", "--stop", "2", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    return out / "paper.html"


def dump_dom(page: pathlib.Path, tmp_path: pathlib.Path) -> str:
    """The DOM of `page` after headless Chromium loaded it."""
    result = subprocess.run(
        [chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom", page.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "Uncaught" not in result.stderr
    return result.stdout


def log_plots(dom: str) -> set:
    """The data-plot keys of the <svg> elements whose vertical axis is logarithmic."""
    return set(re.findall(r'<svg\b[^>]*\bdata-plot="([^"]+)"[^>]*\bdata-y-scale="log"', dom))


def test_report_loads_in_chromium_and_contains_every_plot(report, tmp_path):
    dom = dump_dom(report, tmp_path)
    svgs = re.findall(r"<svg\b", dom)
    assert len(svgs) >= len(PLOTS), f"{len(svgs)} <svg> elements in the rendered DOM"
    captions = [c.lower() for c in re.findall(r"<figcaption[^>]*>(.*?)</figcaption>", dom, re.S)]
    for plot in PLOTS:
        assert any(plot.lower() in c for c in captions), f"no plot captioned {plot!r}: {captions}"
    # Self-contained: nothing is fetched from anywhere.
    assert not re.search(r"""(src|href)=["']https?://""", dom)


def test_report_has_its_log_plots_links_and_provenance(report, tmp_path):
    dom = dump_dom(report, tmp_path)
    missing = set(LOG_PLOTS) - log_plots(dom)
    assert not missing, f"log-scale plots missing: {missing}"
    for file in ["results.csv", "verification.json"]:
        assert f'href="{file}"' in dom
    provenance = re.search(r'<section id="provenance">(.*?)</section>', dom, re.S)
    assert provenance, "no provenance block"
    block = provenance.group(1)
    document = json.loads((report.parent / "verification.json").read_text())
    for fmu in ["plant", "controller"]:
        guid = document["provenance"][fmu]["guid"]
        assert guid.startswith("{") and guid in block, f"{fmu} GUID {guid} not in the provenance block"
    assert document["provenance"]["plant"]["guid"] != document["provenance"]["controller"]["guid"]
    # The same GUIDs as the model descriptions the FMUs were packed from.
    for fmu, xml in [("plant", "FlexibleLink.xml"), ("controller", "FuzzyTSMC.xml")]:
        assert document["provenance"][fmu]["guid"] in (ROOT / "modelDescription" / xml).read_text()


def test_paper_page_shows_the_figures_on_log_axes_and_the_claims(paper, tmp_path):
    assert paper.exists(), "verify wrote no paper.html"
    dom = dump_dom(paper, tmp_path)
    missing = set(PAPER_LOG_PLOTS) - log_plots(dom)
    assert not missing, f"log-scale panels missing: {sorted(missing)}"
    for number in range(6, 18):
        assert f"Figure {number}:" in dom, f"no figure {number}"
    assert "the paper says" in dom.lower() and "verdict" in dom.lower()
    assert 'href="index.html"' in dom
    index = dump_dom(paper.parent / "index.html", tmp_path)
    assert 'href="paper.html"' in index
    scenario = dump_dom(paper.parent / "bump-disturbance-fuzzy" / "report.html", tmp_path)
    assert 'href="../index.html"' in scenario, "a scenario page links back to the matrix"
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
