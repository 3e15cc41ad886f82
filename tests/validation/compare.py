"""Compare a run of the ankle with OpenSim's reference run.

Both are CSVs with the columns of tests/validation/data/opensim_case*.csv:
time, theta [rad], omega [rad/s], then per muscle `<key>_activation`,
`<key>_fiber_length` [m], `<key>_tendon_force` [N], on the same time grid.
The targets (issue 4) are 0.05 deg for the angle and 0.5 % of F0 for every
tendon force, over 0..0.2 s.

    python tests/validation/compare.py REFERENCE.csv OTHER.csv
"""

import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ankle_setup as A  # noqa: E402

ANGLE_TARGET_DEG = 0.05
FORCE_TARGET_PERCENT_F0 = 0.5


def load_csv(path):
    """{column: [values]} of a CSV with a header row."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], [[float(x) for x in r] for r in rows[1:] if r]
    return {h: [r[i] for r in data] for i, h in enumerate(header)}


def keys_of(run):
    return [c[: -len("_tendon_force")] for c in run if c.endswith("_tendon_force")]


def differences(reference, other):
    """Largest differences of `other` from `reference` over the whole run:
    a list of (quantity, value, unit, time, target or None)."""
    t = reference["time"]
    if len(t) != len(other["time"]) or max(abs(a - b) for a, b in zip(t, other["time"])) > 1e-9:
        raise ValueError("the two runs are not on the same time grid")

    def worst(xs, ys, scale):
        d = [abs(x - y) * scale for x, y in zip(xs, ys)]
        i = max(range(len(d)), key=d.__getitem__)
        return d[i], t[i]

    out = []
    v, at = worst(reference["theta"], other["theta"], 180.0 / math.pi)
    out.append(("ankle angle", v, "deg", at, ANGLE_TARGET_DEG))
    for k in keys_of(reference):
        f0 = A.MUSCLES[k][0]
        v, at = worst(reference[f"{k}_tendon_force"], other[f"{k}_tendon_force"], 100.0 / f0)
        out.append((f"{k} tendon force", v, "% of F0", at, FORCE_TARGET_PERCENT_F0))
        v, at = worst(reference[f"{k}_fiber_length"], other[f"{k}_fiber_length"], 1e3)
        out.append((f"{k} fiber length", v, "mm", at, None))
    return out


def within_targets(diffs):
    return all(target is None or v <= target for _, v, _, _, target in diffs)


def markdown_table(rows_by_case):
    """rows_by_case: {case: differences(...)} -> a markdown table."""
    lines = ["| case | quantity | max difference | at t [s] | target |", "|---|---|---|---|---|"]
    for case, diffs in rows_by_case.items():
        for name, v, unit, at, target in diffs:
            tgt = "" if target is None else f"{target} {unit}"
            lines.append(f"| {case} | {name} | {v:.2e} {unit} | {at:.3f} | {tgt} |")
    return "\n".join(lines) + "\n"


def main():
    ref, other = load_csv(sys.argv[1]), load_csv(sys.argv[2])
    d = differences(ref, other)
    print(markdown_table({"-": d}), end="")
    sys.exit(0 if within_targets(d) else 1)


if __name__ == "__main__":
    main()
