#!/usr/bin/env python3
"""Writes the FMI cross-check files of both FMUs from a cosim-runner run.

Layout (fmi-cross-check repository, FMI-CROSS-CHECK-RULES.md 9.1.4 and 9.1.5):

    <out>/fmus/2.0/cs/linux64/<Tool_ID>/<Tool_Version>/<Model>/
        <Model>.fmu  <Model>_in.csv  <Model>_ref.csv  <Model>_ref.opt  README.md

Tool_ID and Tool_Version come from the FMU's generationTool ("flexlink-fmi 0.1.0"). The
experiment is the runner's default scenario (bump-disturbance-fuzzy, Gauss-Seidel) from 0 to
STOP_TIME at the default step, run by `cosim-runner run --stop STOP_TIME`. Each FMU's inputs
(`_in.csv`) and reference (`_ref.csv`) are that run's recorded signals, so an importer that runs
one FMU alone with the given inputs on the StepSize grid reproduces the reference.

Usage: make_crosscheck.py --out DIR [--runner PATH] [--plant FMU] [--controller FMU]
       [--results results.csv]   (reuse a finished run instead of running the runner)
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import interop_helpers as ih  # noqa: E402
from fmpy import read_model_description  # noqa: E402

#: Long enough for the reaching phase (about 0.04 s) and the start of the sliding phase, short
#: enough for the 1 MB limit on each CSV file: 1001 communication points at 1e-4 s.
STOP_TIME = 0.1

#: At most 10 important outputs per reference file (rule 9.1.4), from the runner's columns.
REFERENCE_OUTPUTS = {
    "FlexibleLink": ["theta", "theta_dot", "q[1]", "q_dot[1]", "w_tip", "tau_d_total", "energy"],
    "FuzzyTSMC": ["u", "theta_d", "e", "s", "V", "p", "r"],
}
SIDE = {"FlexibleLink": "plant", "FuzzyTSMC": "controller"}

MAX_CSV_BYTES = 1_000_000


def literal(x: float) -> str:
    """A C floating-point literal that parses back to the same double."""
    text = repr(float(x))
    if text in ("nan", "inf", "-inf"):
        raise ValueError(f"{text} cannot be written to a cross-check CSV")
    return text


def write_csv(path: pathlib.Path, table) -> None:
    """Cross-check CSV: quoted names in the first line, unquoted C literals, `,` separators."""
    names = table.dtype.names
    lines = [",".join(f'"{n}"' for n in names)]
    for row in table:
        lines.append(",".join(literal(row[n]) for n in names))
    path.write_text("\n".join(lines) + "\n")
    if path.stat().st_size > MAX_CSV_BYTES:
        raise SystemExit(f"{path}: {path.stat().st_size} bytes, more than the 1 MB rule allows")


def reference_table(results: ih.Results, model: str):
    import numpy as np

    outputs = REFERENCE_OUTPUTS[model]
    side = SIDE[model]
    table = np.zeros(len(results.time), dtype=[("time", np.float64)] + [(o, np.float64)
                                                                        for o in outputs])
    table["time"] = results.time
    for name in outputs:
        table[name] = results.column(f"{side}.{name}")
    return table


def tool_of(md) -> tuple[str, str]:
    parts = (md.generationTool or "").split()
    if len(parts) != 2:
        raise SystemExit(f"generationTool {md.generationTool!r} is not '<tool> <version>'")
    return parts[0], parts[1]


README = """# {model}

{description}

Exported by {tool} {version} (FMI 2.0 Co-Simulation, linux64), from the repository's
`dist/{model}.fmu`.

## Experiment

The runner's default scenario `bump-disturbance-fuzzy` (collocated fuzzy TSMC on the bump
reference with the built-in disturbance profile, N = 1, theta(0) = 0.01 rad), coupled
Gauss-Seidel at the communication step StepSize = {step} s from {start} s to {stop} s, run by

    cosim-runner run --stop {stop} --out DIR

`{model}_ref.csv` holds {n_ref} of the {side}'s outputs at every communication point of that run,
`{model}_in.csv` the {side}'s inputs from the same run.

## Inputs

{inputs}

Apply the inputs at each communication point t_k = StartTime + k StepSize right before
`fmi2DoStep(t_k, StepSize)`; the FMU holds them over the step (`canInterpolateInputs="false"`).
At a sample time linear interpolation returns the sample itself, so an importer on this grid
gets exactly the run's inputs.

## Parameters

{parameters}
"""

INPUTS = {
    "plant": "`u` at time t_k is the controller's torque that the run held over [t_k, t_k + h]; "
    "`tau_d` (the external disturbance input) is 0, the disturbance profile is built in "
    "(`disturbance = 1`).",
    "controller": "The controller is sampled-data: `fmi2DoStep(t_k, h)` computes u for "
    "t_k + h from the measurements of the plant at t_k + h, set before the call. The table "
    "therefore holds at time t_k the plant's outputs at t_(k+1) (one step ahead). The "
    "initialization (at StartTime) reads the plant's outputs at StartTime: they are the left "
    "value of a discontinuity at StartTime, preceded by one sample at StartTime - StepSize. "
    "`theta_d_in`, `theta_d_dot_in` and `theta_d_ddot_in` are unused with `trajectory = 0` "
    "and are 0.",
}


def write_model_dir(
    out: pathlib.Path, fmu: pathlib.Path, results: ih.Results, scenario: dict
) -> pathlib.Path:
    md = read_model_description(str(fmu))
    model = md.modelName
    side = SIDE[model]
    tool, version = tool_of(md)
    model_dir = out / "fmus" / "2.0" / "cs" / "linux64" / tool / version / model
    if model_dir.exists():
        shutil.rmtree(model_dir)
    model_dir.mkdir(parents=True)
    shutil.copyfile(fmu, model_dir / f"{model}.fmu")
    inputs = (ih.plant_input_table if side == "plant" else ih.controller_input_table)(results)
    write_csv(model_dir / f"{model}_in.csv", inputs)
    write_csv(model_dir / f"{model}_ref.csv", reference_table(results, model))
    t = results.time
    step = scenario["step"]
    tolerance = float(md.defaultExperiment.tolerance) if md.defaultExperiment else 1e-9
    (model_dir / f"{model}_ref.opt").write_text(
        f"StartTime, {literal(t[0])}\nStopTime, {literal(t[-1])}\nStepSize, {literal(step)}\n"
        f"RelTol, {literal(tolerance)}\nOutputIntervalLength, {literal(step)}\n"
    )
    parameters = "\n".join(
        f"- `{name}` = {str(value).lower() if isinstance(value, bool) else value}"
        for name, value in scenario[side]["parameters"].items()
    )
    (model_dir / "README.md").write_text(
        README.format(
            model=model,
            description=md.description,
            tool=tool,
            version=version,
            step=literal(step),
            start=literal(t[0]),
            stop=literal(t[-1]),
            n_ref=len(REFERENCE_OUTPUTS[model]),
            side=side,
            inputs=INPUTS[side],
            parameters="Set as start values before initialization (all others keep their "
            "start values):\n\n" + parameters,
        )
    )
    return model_dir


def make_crosscheck(
    out: pathlib.Path,
    plant: pathlib.Path,
    controller: pathlib.Path,
    results_csv: pathlib.Path | None = None,
) -> list[pathlib.Path]:
    """Writes both model folders into `out`; returns them (plant, controller)."""
    scenario = dict(ih.DEFAULT_SCENARIO, stop=STOP_TIME)
    with tempfile.TemporaryDirectory(prefix="crosscheck-run-") as tmp:
        if results_csv is None:
            # The runner's verifier is not consulted: its sliding-phase checks start at 1 s,
            # after this short run; the full default run is verified by the interop tests.
            run = ih.run_runner(
                pathlib.Path(tmp) / "run", stop=STOP_TIME, plant=plant, controller=controller
            )
            results_csv = run / "results.csv"
        results = ih.read_results(results_csv)
    return [write_model_dir(out, fmu, results, scenario) for fmu in (plant, controller)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--plant", type=pathlib.Path, default=ih.ROOT / "dist/FlexibleLink.fmu")
    parser.add_argument("--controller", type=pathlib.Path,
                        default=ih.ROOT / "dist/FuzzyTSMC.fmu")
    parser.add_argument("--results", type=pathlib.Path, default=None,
                        help="results.csv of a finished default-scenario run to reuse")
    args = parser.parse_args(argv)
    for path in make_crosscheck(args.out, args.plant.resolve(), args.controller.resolve(),
                                args.results):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
