#!/usr/bin/env python3
"""Compares `results.csv` and `verification.json` of every built-in scenario between two builds.

    compare_results.py rev REF [--tolerance T] [--keep]
        builds REF (any git revision) in a temporary git worktree, target/compare-results/tree
        (its target directory, target/compare-results/target, is kept between calls, so a second
        comparison rebuilds the workspace's crates but not their dependencies), builds the working tree, runs `cosim-runner verify` (every built-in scenario)
        with each build's own runner and FMUs, and compares the two output folders.
    compare_results.py dirs REF_DIR NEW_DIR [--tolerance T]
        compares two existing `cosim-runner verify` output folders.

Per scenario and file it prints one line: byte-identical, equal values (same numbers written
differently), or the largest relative difference |a - b| / max(|a|, |b|) and where, per column
of results.csv (the worst columns first) and per value of verification.json.

What is compared in verification.json: every number (relative difference, as in the CSV),
every verdict and every other string or Boolean (exactly: a differing verdict or text is a
difference at any tolerance), and the shape (keys, list lengths). Excluded: the provenance that
names the build and the moment rather than the run, that is `provenance.command_line` (paths),
`provenance.version`, `provenance.git_revision`, `provenance.date` and `provenance.plant`,
`provenance.controller` (each FMU's path, model name and GUID). The run's definition in the
provenance (coupling, step, start, stop, output interval, changed parameters) is compared.

Exit code 0 when every difference is at most the tolerance (default 0: every value equal as a
double) and the same scenarios and verdicts are on both sides, 1 otherwise, 2 for bad input.
"""

import argparse
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

FILES = ("results.csv", "verification.json")
EXCLUDED = {
    ("provenance", "command_line"),
    ("provenance", "version"),
    ("provenance", "git_revision"),
    ("provenance", "date"),
    ("provenance", "plant"),
    ("provenance", "controller"),
}


class Refused(Exception):
    """Bad input: one line naming the culprit, exit code 2."""


def relative_difference(a: float, b: float) -> float:
    """|a - b| / max(|a|, |b|); 0 for equal values (two NaNs included), inf when one is not finite."""
    if a == b or (math.isnan(a) and math.isnan(b)):
        return 0.0
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    return abs(a - b) / max(abs(a), abs(b))


class FileComparison:
    """The outcome of comparing one file: the largest numeric differences and anything else that
    differs (shape, text, verdicts), which no tolerance accepts."""

    def __init__(self, name: str):
        self.name = name
        self.byte_identical = False
        self.worst: dict[str, tuple[float, str]] = {}  # column or path -> (difference, where)
        self.differing_values = 0
        self.mismatches: list[str] = []

    def number(self, key: str, a: float, b: float, where: str) -> None:
        d = relative_difference(a, b)
        if d > 0.0:
            self.differing_values += 1
            if d > self.worst.get(key, (0.0, ""))[0]:
                self.worst[key] = (d, where)

    def largest(self) -> float:
        return max((d for d, _ in self.worst.values()), default=0.0)

    def within(self, tolerance: float) -> bool:
        return not self.mismatches and self.largest() <= tolerance

    def line(self, tolerance: float) -> str:
        if self.byte_identical:
            return f"{self.name}: byte-identical"
        parts = []
        if self.mismatches:
            shown = "; ".join(self.mismatches[:5])
            more = len(self.mismatches) - 5
            parts.append(f"DIFFERS: {shown}" + (f" (and {more} more)" if more > 0 else ""))
        if self.worst:
            ranked = sorted(self.worst.items(), key=lambda kv: -kv[1][0])
            shown = ", ".join(f"{k} {d:.3e} ({w})" for k, (d, w) in ranked[:6])
            more = len(ranked) - 6
            verdict = "within" if self.largest() <= tolerance else "BEYOND"
            parts.append(
                f"largest relative difference {self.largest():.3e}, {verdict} the tolerance "
                f"{tolerance:g}; {self.differing_values} values in {len(ranked)} "
                f"{'columns' if self.name.endswith('.csv') else 'places'} differ: {shown}"
                + (f" (and {more} more)" if more > 0 else "")
            )
        if not parts:
            excluded = " (provenance excluded)" if self.name.endswith(".json") else ""
            parts.append(f"equal values, not byte-identical{excluded}")
        return f"{self.name}: " + "; ".join(parts)


def compare_csv(name: str, ref: pathlib.Path, new: pathlib.Path) -> FileComparison:
    result = FileComparison(name)
    with open(ref, encoding="utf-8") as fa, open(new, encoding="utf-8") as fb:
        header_a, header_b = fa.readline(), fb.readline()
        if header_a != header_b:
            result.mismatches.append(
                f"columns differ: {header_a.strip()[:120]!r} vs {header_b.strip()[:120]!r}"
            )
            return result
        columns = header_a.strip().split(",")
        rows = 0
        while True:
            a, b = fa.readline(), fb.readline()
            if not a or not b:
                if a or b:
                    longer = "reference" if a else "new"
                    result.mismatches.append(f"the {longer} file has more than {rows} rows")
                break
            rows += 1
            if a == b:
                continue
            va, vb = a.strip().split(","), b.strip().split(",")
            if len(va) != len(columns) or len(vb) != len(columns):
                result.mismatches.append(f"row {rows}: not {len(columns)} fields")
                continue
            where = f"row {rows}, {columns[0]} = {va[0]}"
            for column, x, y in zip(columns, va, vb):
                if x != y:
                    try:
                        result.number(column, float(x), float(y), where)
                    except ValueError:
                        result.mismatches.append(f"{column} at {where}: {x!r} vs {y!r}")
    return result


def compare_json_values(result: FileComparison, path: tuple, a, b) -> None:
    if path in EXCLUDED:
        return
    label = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")
    numbers = (int, float)
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or isinstance(b, str):
        if a != b or type(a) is not type(b):
            result.mismatches.append(f"{label}: {a!r} vs {b!r}")
    elif isinstance(a, numbers) and isinstance(b, numbers):
        result.number(label, float(a), float(b), label)
    elif a is None or b is None:
        # null stands for a non-finite number in verification.json.
        if a is not b:
            result.mismatches.append(f"{label}: {a!r} vs {b!r}")
    elif isinstance(a, dict) and isinstance(b, dict):
        if list(a) != list(b):
            result.mismatches.append(f"{label or 'top level'}: keys {list(a)} vs {list(b)}")
            return
        for key in a:
            compare_json_values(result, path + (key,), a[key], b[key])
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            result.mismatches.append(f"{label}: {len(a)} vs {len(b)} entries")
        for i, (x, y) in enumerate(zip(a, b)):
            # A check is named: say which, not only its index.
            key = x.get("name", i) if isinstance(x, dict) and path == ("checks",) else i
            compare_json_values(result, path + (key,), x, y)
    else:
        result.mismatches.append(f"{label}: {type(a).__name__} vs {type(b).__name__}")


def compare_json(name: str, ref: pathlib.Path, new: pathlib.Path) -> FileComparison:
    result = FileComparison(name)
    try:
        a = json.loads(ref.read_text(encoding="utf-8"))
        b = json.loads(new.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        result.mismatches.append(f"unreadable: {e}")
        return result
    compare_json_values(result, (), a, b)
    return result


def scenarios(folder: pathlib.Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if (p / "verification.json").is_file())


def compare_dirs(ref: pathlib.Path, new: pathlib.Path, tolerance: float) -> bool:
    """Prints one line per file; True when everything is within the tolerance."""
    for folder in (ref, new):
        if not folder.is_dir():
            raise Refused(f"{folder}: no such folder")
    names_a, names_b = scenarios(ref), scenarios(new)
    if not names_a and not names_b:
        raise Refused(f"{ref}, {new}: no scenario folder (with a verification.json) in either")
    ok = True
    for only, side in ((set(names_a) - set(names_b), "reference"), (set(names_b) - set(names_a), "new")):
        for name in sorted(only):
            print(f"{name}: DIFFERS: only in the {side} output")
            ok = False
    files = 0
    for name in sorted(set(names_a) & set(names_b)):
        for file in FILES:
            a, b = ref / name / file, new / name / file
            label = f"{name}/{file}"
            if not (a.is_file() and b.is_file()):
                print(f"{label}: DIFFERS: missing in the {'reference' if not a.is_file() else 'new'} output")
                ok = False
                continue
            files += 1
            if a.read_bytes() == b.read_bytes():
                result = FileComparison(label)
                result.byte_identical = True
            elif file.endswith(".csv"):
                result = compare_csv(label, a, b)
            else:
                result = compare_json(label, a, b)
            print(result.line(tolerance))
            ok = ok and result.within(tolerance)
    verdict = "every file within" if ok else "DIFFERENCES beyond"
    print(f"{files} files of {len(set(names_a) & set(names_b))} scenarios compared: {verdict} the tolerance {tolerance:g}")
    return ok


def run(command: list[str], cwd: pathlib.Path, allowed=(0,)) -> int:
    print("+", " ".join(str(c) for c in command), f"(in {cwd})", flush=True)
    code = subprocess.run(command, cwd=cwd).returncode
    if code not in allowed:
        raise RuntimeError(f"`{' '.join(str(c) for c in command)}` in {cwd} exited with {code}")
    return code


def verify(tree: pathlib.Path, out: pathlib.Path) -> int:
    """`cosim-runner verify` of the build in `tree` with its own FMUs into `out`; its exit code
    (1 when a check expected to hold failed; the folder is written either way)."""
    code = run(
        [
            tree / "target/release/cosim-runner",
            "verify",
            "--out",
            out,
            "--plant",
            tree / "dist/FlexibleLink.fmu",
            "--controller",
            tree / "dist/FuzzyTSMC.fmu",
        ],
        tree,
        allowed=(0, 1),
    )
    if not (out / "index.html").is_file():
        raise RuntimeError(f"{out}: `cosim-runner verify` wrote no matrix (exit code {code})")
    return code


def compare_revision(reference: str, tolerance: float, keep: bool) -> bool:
    root = pathlib.Path(
        subprocess.run(
            ["git", "rev-parse", "--show-toplevel"], capture_output=True, text=True, check=True
        ).stdout.strip()
    )
    resolved = subprocess.run(
        ["git", "rev-parse", "--verify", "--quiet", f"{reference}^{{commit}}"],
        cwd=root,
        capture_output=True,
        text=True,
    )
    if resolved.returncode != 0:
        raise Refused(f"REF={reference}: not a git revision of {root}")
    commit = resolved.stdout.strip()
    make = os.environ.get("MAKE", "make")
    # Under target/ (ignored by git, removed by `make clean`): the worktree at a fixed path, so
    # that its build in the kept target directory reuses the dependencies from the last time.
    base = root / "target" / "compare-results"
    tree, ref_target = base / "tree", base / "target"
    ref_target.mkdir(parents=True, exist_ok=True)
    subprocess.run(["git", "worktree", "remove", "--force", tree], cwd=root, capture_output=True)
    subprocess.run(["git", "worktree", "prune"], cwd=root, check=True)
    shutil.rmtree(tree, ignore_errors=True)
    work = pathlib.Path(tempfile.mkdtemp(prefix="outputs-", dir=base))
    try:
        run(["git", "worktree", "add", "--detach", tree, commit], root)
        (tree / "target").symlink_to(ref_target)
        run([make, "--no-print-directory", "fmus", "runner"], tree)
        run([make, "--no-print-directory", "fmus", "runner"], root)
        ref_code = verify(tree, work / "out-reference")
        new_code = verify(root, work / "out-new")
        print(f"reference {reference} = {commit[:12]}, new = the working tree of {root}")
        ok = compare_dirs(work / "out-reference", work / "out-new", tolerance)
        if ref_code != new_code:
            print(f"DIFFERS: `cosim-runner verify` exited with {ref_code} (reference) and {new_code} (new)")
            ok = False
        return ok
    finally:
        subprocess.run(["git", "worktree", "remove", "--force", tree], cwd=root)
        if keep:
            print(f"outputs kept in {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="mode", required=True)
    rev = sub.add_parser("rev", help="build REF in a temporary worktree and compare with the working tree")
    rev.add_argument("reference", metavar="REF")
    rev.add_argument("--keep", action="store_true", help="keep both output folders")
    dirs = sub.add_parser("dirs", help="compare two `cosim-runner verify` output folders")
    dirs.add_argument("ref_dir", type=pathlib.Path)
    dirs.add_argument("new_dir", type=pathlib.Path)
    for p in (rev, dirs):
        p.add_argument("--tolerance", type=float, default=0.0, help="largest relative difference accepted (default 0)")
    args = parser.parse_args(argv)
    try:
        if not (math.isfinite(args.tolerance) and args.tolerance >= 0.0):
            raise Refused(f"--tolerance {args.tolerance}: not a finite number >= 0")
        if args.mode == "rev":
            ok = compare_revision(args.reference, args.tolerance, args.keep)
        else:
            ok = compare_dirs(args.ref_dir, args.new_dir, args.tolerance)
    except Refused as e:
        print(f"compare-results: {e}", file=sys.stderr)
        return 2
    except (RuntimeError, OSError, subprocess.CalledProcessError) as e:
        print(f"compare-results: {e}", file=sys.stderr)
        return 1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
