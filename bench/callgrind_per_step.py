#!/usr/bin/env python3
"""Instructions per communication step, per function, from two callgrind profiles of the same
command with different stop times: the exclusive (self) cost of each function in the longer run
minus that in the shorter run, divided by the steps between them (start-up cancels).

    valgrind --tool=callgrind --callgrind-out-file=cg-1.out target/release/cosim-runner run --step 1e-4 --stop 1 --no-results
    valgrind --tool=callgrind --callgrind-out-file=cg-2.out target/release/cosim-runner run --step 1e-4 --stop 2 --no-results
    python3 bench/callgrind_per_step.py cg-1.out cg-2.out 10000

prints one line per function (instructions per step, calls per step, name), largest first, and
the total, which is the figure of bench/README.md's method.
"""
import collections
import re
import sys


def exclusive_costs(path):
    """(self cost, calls) per function name of a callgrind out file (positions and names may be
    compressed as `(id) name` on first use and `(id)` after)."""
    names = {}
    cost = collections.Counter()
    calls = collections.Counter()
    function = callee = None
    after_calls = False

    def name_of(text):
        m = re.match(r"\((\d+)\)(?: (.*))?", text)
        if not m:
            return text
        if m.group(2) is not None:
            names[m.group(1)] = m.group(2)
        return names.get(m.group(1), m.group(1))

    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("fn="):
                function = name_of(line[3:])
            elif line.startswith("cfn="):
                callee = name_of(line[4:])
            elif line.startswith("calls="):
                calls[callee] += int(line[6:].split()[0])
                after_calls = True
            elif line[:1].isdigit() or line[:1] in "+-*":
                fields = line.split()
                if len(fields) >= 2:
                    # The cost line after `calls=` is the call's inclusive cost, not self cost.
                    if after_calls:
                        after_calls = False
                    else:
                        cost[function] += int(fields[1])
    return cost, calls


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    shorter, longer, steps = sys.argv[1], sys.argv[2], float(sys.argv[3])
    (cost_a, calls_a), (cost_b, calls_b) = exclusive_costs(shorter), exclusive_costs(longer)
    per_step = {f: (cost_b[f] - cost_a[f]) / steps for f in set(cost_a) | set(cost_b)}
    for f in sorted(per_step, key=lambda f: -per_step[f]):
        if abs(per_step[f]) >= 1:
            print(f"{per_step[f]:9.1f}  {(calls_b[f] - calls_a[f]) / steps:6.2f} calls  {f}")
    print(f"{sum(per_step.values()):9.1f}  total")


if __name__ == "__main__":
    main()
