"""Plots and tables of docs/validation.md.

    .venv/bin/python tests/validation/plot_validation.py

runs `cargo test --test thelen2003` with THELEN_VALIDATION_OUT set and
`pytest tests/validation/test_fmu_vs_opensim.py` (so the tables are the
tests' own output), then draws, for cases 1 and 2,
ankle angle, tendon forces and fiber lengths of

- the Rust thelen2003 model against OpenSim 4.6 (docs/img/validation_thelen2003_case*.png)
- the thesis model against OpenSim 4.6 (docs/img/validation_thesis_case*.png)

with the differences beside each, and replaces the tables between the
`<!-- BEGIN name -->` / `<!-- END name -->` markers of docs/validation.md.
OpenSim's runs are tests/validation/data/opensim_case*.csv
(tests/validation/opensim_model.py writes them).
"""

import math
import os
import re
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import ankle_setup as A  # noqa: E402
import compare  # noqa: E402

COLORS = {"soleus": "tab:blue", "gasmed": "tab:orange", "gaslat": "tab:green", "tibant": "tab:red"}


def run_tests(out):
    env = dict(os.environ, THELEN_VALIDATION_OUT=out)
    subprocess.run(["cargo", "test", "--test", "thelen2003", "--", "--nocapture"],
                   cwd=ROOT, env=env, check=True)


def plot(case, ref, other, label, path):
    t = [x * 1e3 for x in ref["time"]]
    keys = compare.keys_of(ref)
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    ax[0, 0].plot(t, [math.degrees(x) for x in ref["theta"]], "k-", label="OpenSim 4.6")
    ax[0, 0].plot(t, [math.degrees(x) for x in other["theta"]], "k--", label=label)
    ax[0, 1].plot(t, [math.degrees(a - b) for a, b in zip(other["theta"], ref["theta"])], "k-")
    for k in keys:
        f0 = A.MUSCLES[k][0]
        c = COLORS[k]
        ax[1, 0].plot(t, ref[f"{k}_tendon_force"], "-", color=c, label=f"{k}")
        ax[1, 0].plot(t, other[f"{k}_tendon_force"], "--", color=c)
        ax[1, 1].plot(t, [(a - b) / f0 * 100 for a, b in
                          zip(other[f"{k}_tendon_force"], ref[f"{k}_tendon_force"])], "-", color=c, label=k)
        ax[2, 0].plot(t, [x * 1e3 for x in ref[f"{k}_fiber_length"]], "-", color=c, label=k)
        ax[2, 0].plot(t, [x * 1e3 for x in other[f"{k}_fiber_length"]], "--", color=c)
        ax[2, 1].plot(t, [(a - b) * 1e3 for a, b in
                          zip(other[f"{k}_fiber_length"], ref[f"{k}_fiber_length"])], "-", color=c, label=k)
    ax[0, 0].set_ylabel("ankle angle [deg]")
    ax[1, 0].set_ylabel("tendon force [N]")
    ax[2, 0].set_ylabel("fiber length [mm]")
    ax[0, 1].set_ylabel(f"{label} - OpenSim [deg]")
    ax[1, 1].set_ylabel(f"{label} - OpenSim [% of F0]")
    ax[2, 1].set_ylabel(f"{label} - OpenSim [mm]")
    ax[0, 0].legend(loc="best", fontsize=8)
    ax[1, 0].legend(loc="best", fontsize=8, title="solid OpenSim, dashed " + label, title_fontsize=8)
    for a in ax.flat:
        a.grid(True, alpha=0.3)
    for a in ax[2]:
        a.set_xlabel("time [ms]")
    fig.suptitle(f"Case {case}: {label} against OpenSim 4.6 (Thelen2003Muscle)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def replace_block(text, name, body):
    pattern = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
    if not pattern.search(text):
        raise SystemExit(f"docs/validation.md has no {name} markers")
    return pattern.sub(lambda m: m.group(1) + body + m.group(2), text)


def main():
    img = os.path.join(ROOT, "docs", "img")
    os.makedirs(img, exist_ok=True)
    with tempfile.TemporaryDirectory() as out:
        run_tests(out)
        for case in (1, 2):
            ref = compare.load_csv(os.path.join(HERE, "data", f"opensim_case{case}.csv"))
            rust = compare.load_csv(os.path.join(out, f"rust_case{case}.csv"))
            thesis = compare.load_csv(os.path.join(out, f"thesis_case{case}.csv"))
            plot(case, ref, rust, "thelen2003", os.path.join(img, f"validation_thelen2003_case{case}.png"))
            plot(case, ref, thesis, "thesis", os.path.join(img, f"validation_thesis_case{case}.png"))
        tables = {name: open(os.path.join(out, f"{name}.md")).read()
                  for name in ("differences", "decomposition")}
    # The packed FMU through fmpy (the test writes its own table).
    subprocess.run([sys.executable, "-m", "pytest", "-q", os.path.join(HERE, "test_fmu_vs_opensim.py")],
                   cwd=ROOT, check=True)
    tables["fmu"] = open(os.path.join(ROOT, "out", "validation", "fmu_vs_opensim.md")).read()
    tables["motion"] = open(os.path.join(ROOT, "out", "validation", "start_in_motion_vs_opensim.md")).read()
    doc = os.path.join(ROOT, "docs", "validation.md")
    text = open(doc).read()
    for name, body in tables.items():
        text = replace_block(text, name, body)
    open(doc, "w").write(text)
    print("wrote docs/img/validation_*.png and the tables of docs/validation.md")


if __name__ == "__main__":
    main()
