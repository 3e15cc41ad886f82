#!/usr/bin/env python3
"""Draws the ankle's electrical network (docs/img/circuit.svg) from the
netlist that ankle-netlist writes, so the picture shows the deck's own
elements and node names.

    .venv/bin/python scripts/draw_circuit.py                 # case 2, mode 1
    .venv/bin/python scripts/draw_circuit.py --deck my.cir --out my.svg

Top: the joint node w (angular velocity) with the inertia capacitor Cw, the
external-moment source and one current source r_i*FT_i per muscle (mode 2:
a nonlinear conductance, since FT depends on V(w)). Below: the integrator
nodes (theta, a_i, LM_i) as current sources charging 1 F capacitors, and the
algebraic chain from the states to each muscle's tendon force.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def read_deck(path: Path | None, case: int, mode: int) -> str:
    if path is not None:
        return path.read_text()
    cmd = ["cargo", "run", "--quiet", "--bin", "ankle-netlist", "--", "--case", str(case), "--mode", str(mode)]
    return subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout


def parse(deck: str):
    """(elements, comments): element name -> its node list; name -> the first
    line of the comment above it."""
    elements, comments, comment = {}, {}, []
    for line in deck.splitlines()[1:]:
        if line.startswith("*"):
            comment.append(line[1:].strip())
            continue
        if line.startswith(".control"):
            break
        if line and line[0].isalpha():
            words = line.split()
            name = words[0]
            n_nodes = 4 if name[0] in "GE" else 2
            elements[name] = words[1 : 1 + n_nodes]
            comments[name] = comment[0] if comment else ""
        comment = []
    return elements, comments


def draw(deck: str, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.fonttype"] = "none"  # text stays text: small, searchable SVG
    from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch

    elements, comments = parse(deck)
    muscles = [n[3:] for n in elements if n.startswith("Bm_")]
    mode2 = any(n.startswith("Bfce_") for n in elements)
    n_int = 1 + len(muscles) * (1 if mode2 else 2)
    width = max(13.0, 1.2 + 1.55 * n_int)
    fig, ax = plt.subplots(figsize=(width, 7.6))
    ax.set_xlim(0, width)
    ax.set_ylim(0, 7.6)
    ax.axis("off")

    def wire(x0, y0, x1, y1, **kw):
        ax.plot([x0, x1], [y0, y1], color=kw.get("color", "black"), lw=kw.get("lw", 1.4))

    def ground(x, y):
        for i, w in enumerate((0.22, 0.14, 0.06)):
            wire(x - w, y - 0.07 * i, x + w, y - 0.07 * i)

    def capacitor(x, y_top, y_bot, label, sub=""):
        ym = 0.5 * (y_top + y_bot)
        wire(x, y_top, x, ym + 0.06)
        wire(x, ym - 0.06, x, y_bot)
        wire(x - 0.22, ym + 0.06, x + 0.22, ym + 0.06, lw=2.4)
        wire(x - 0.22, ym - 0.06, x + 0.22, ym - 0.06, lw=2.4)
        ax.text(x + 0.3, ym, label, va="center", fontsize=9)
        if sub:
            ax.text(x + 0.3, ym - 0.28, sub, va="center", fontsize=7.5, color="dimgray")
        ground(x, y_bot)

    def source(x, y_top, y_bot, label, sub="", up=True, kind="current"):
        ym = 0.5 * (y_top + y_bot)
        wire(x, y_top, x, ym + 0.25)
        wire(x, ym - 0.25, x, y_bot)
        if kind == "conductance":
            ax.add_patch(FancyBboxPatch((x - 0.12, ym - 0.25), 0.24, 0.5, boxstyle="square,pad=0",
                                        fc="white", ec="black", lw=1.4))
            ax.plot([x - 0.2, x + 0.2], [ym - 0.3, ym + 0.3], color="black", lw=1.0)
        else:
            ax.add_patch(Circle((x, ym), 0.25, fc="white", ec="black", lw=1.4))
            dy = 0.15 if up else -0.15
            ax.add_patch(FancyArrowPatch((x, ym - dy), (x, ym + dy), arrowstyle="-|>", mutation_scale=10, lw=1.2))
        ax.text(x + 0.32, ym, label, va="center", fontsize=9)
        if sub:
            ax.text(x + 0.32, ym - 0.28, sub, va="center", fontsize=7.5, color="dimgray")
        ground(x, y_bot)

    # ---- the joint node w ----
    y_w, y_g = 6.6, 4.7
    xs = [0.8, 2.4] + [4.0 + 2.25 * i for i in range(len(muscles))]
    wire(xs[0], y_w, xs[-1], y_w, lw=2.2)
    ax.text(xs[0] - 0.1, y_w + 0.2, "node w: angular velocity ω  [V = rad/s]", fontsize=11, weight="bold")
    capacitor(xs[0], y_w, y_g, "Cw = I", "foot inertia")
    source(xs[1], y_w, y_g, "Iext", "external moment")
    for x, m in zip(xs[2:], muscles):
        if mode2:
            source(x, y_w, y_g, f"Bm_{m}", "r·FT(θ, ω, a): nonlinear\nconductance (damper)", kind="conductance")
        else:
            source(x, y_w, y_g, f"Bm_{m}", "I = r(θ)·FT  [N·m]")
    for x in xs:
        ax.plot([x], [y_w], "o", color="black", ms=4)

    # ---- integrator nodes ----
    y_top, y_bot = 3.5, 1.8
    ax.text(0.4, 3.8, "integrator nodes (each capacitor 1 F): the current is the state's rate, the voltage the state\n"
            + ("(θ in rad; activation a, MODEL.md 4; rigid tendon: LM follows θ algebraically, MODEL.md 8)" if mode2 else
               "(θ in rad; activation a, MODEL.md 4; fiber length LM in m, the tendon inductor's state, MODEL.md 7)"),
            fontsize=10, weight="bold")

    def integrator(x, node, feed, rate):
        wire(x, y_top, x + 0.75, y_top)
        ax.plot([x + 0.375], [y_top], "o", color="black", ms=4)
        ax.text(x + 0.375, y_top + 0.12, node, fontsize=9, weight="bold", ha="center")
        source(x, y_top, y_bot, "", up=True)
        capacitor(x + 0.75, y_top, y_bot, "")
        ax.text(x + 0.375, y_bot - 0.42, feed, fontsize=7.5, ha="center")
        ax.text(x + 0.375, y_bot - 0.64, rate, fontsize=7.5, color="dimgray", ha="center")

    integrator(0.8, "theta", "Gtheta", "I = V(w) = ω")
    x = 0.8 + 1.55
    for m in muscles:
        integrator(x, f"a_{m}", f"Ba_{m}", "I = da/dt")
        x += 1.55
        if f"Clm_{m}" in elements:
            integrator(x, f"lm_{m}", f"Blm_{m}", "I = dLM/dt")
            x += 1.55
    # ---- the algebraic chain ----
    chain = ("lmt, r (path, MODEL.md 3) -> ca = cos α -> eps = (lMT - LM·cos α - lts)/lts -> "
             "ft = F0·ft(eps) (tendon, MODEL.md 6) -> fl, fpe, f -> vm = fv⁻¹(f) (MODEL.md 5, 7)")
    if mode2:
        chain = ("lmt, r (MODEL.md 3) -> al = lMT - lts -> lm, ca, vm = cos α·(-r)·ω (rigid tendon, MODEL.md 8) "
                 "-> fl, fpe, Fce (Günther, MODEL.md 5) -> ft = (Fce + F0·fpe)·cos α")
    ax.text(0.4, 0.55, "algebraic nodes per muscle (B voltage sources): " + chain, fontsize=8.2, wrap=True)
    title = "ankle-fmu as an electrical network (force-current analogy), control mode " + ("2" if mode2 else "1")
    ax.text(0.4, 7.3, title, fontsize=12, weight="bold")
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--deck", type=Path, help="a deck written by ankle-netlist (default: write one)")
    ap.add_argument("--case", type=int, default=2)
    ap.add_argument("--mode", type=int, default=1)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img" / "circuit.svg")
    args = ap.parse_args(argv)
    deck = read_deck(args.deck, args.case, args.mode)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    draw(deck, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
