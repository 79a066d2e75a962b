#!/usr/bin/env python3
"""The interleaved A/B pairs of paired_benchmark as a Markdown section.

    /usr/bin/python3 scripts/paired_report.py [OUT_DIR]   # prints the section

benchmarks_report.py includes it in docs/benchmarks.md when
OUT_DIR/paired_benchmark.json exists. Standard library only.
"""

import json
import os
import sys

TARGET_SPEEDUP = 10.0  # proposed vs paper-faithful at 5 x 100 (issue 15)
PAPER_ROWS_CUT = 0.643  # the paper: -64.3% residual elements,
PAPER_VARIABLES_CUT = 0.50  # -50% variables,
PAPER_SPEEDUP = 686.6 / 169.6  # 686.6 -> 169.6 ms on a Jetson TX2

WHAT = {
    "paper_faithful": "proposed + pruning vs paper-faithful",
    "pruning": "pruning on vs off (proposed)",
    "analytic_jacobians": "analytic vs autodiff Jacobians",
    "schur_vs_drop": "Schur vs drop marginalization",
    "solver_settings": "proposed vs paper solver settings",
    "stacked_blocks": "stacked vs one block per measurement",
    "eigen_sparse": "EIGEN_SPARSE vs SUITE_SPARSE",
    "cx_sparse": "CX_SPARSE vs SUITE_SPARSE",
    "dogleg": "Dogleg vs Levenberg-Marquardt",
    "one_thread": "1 vs 2 Ceres threads",
    "early_stop": "early stop (1%) vs Ceres' stopping rules alone",
    "no_jacobi_scaling": "without vs with Jacobi scaling",
    "paper_pruning_in_paper_faithful": "paper's pruning, paper-faithful pipeline",
    "paper_pruning_in_proposed": "paper's pruning, proposed pipeline",
    "pruning_in_proposed": "swarmfuse's pruning, proposed pipeline",
}


def fields(name):
    """'Paired/what/A:config:proposed/n:5/.../B:...' -> (what, a_fields, b_fields)."""
    parts = name.split("/")
    what, side, out = parts[1], None, {"A": {}, "B": {}}
    for p in parts[2:]:
        if p.startswith("A:") or p.startswith("B:"):
            side, p = p[0], p[2:]
        k, _, v = p.partition(":")
        out[side][k] = v
    return what, out["A"], out["B"]


def load(out_dir):
    path = os.path.join(out_dir, "paired_benchmark.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def cut(a, b):
    return f"{100 * (b / a - 1):+.1f}%".replace("-", "−") if a else "—"


def ratio(b):
    return (f"**×{b['ratio_median']:.2f}** ({b['ratio_q25']:.2f}–{b['ratio_q75']:.2f})")


def section(out_dir):
    doc = load(out_dir)
    if not doc:
        return []
    rows = [b for b in doc["benchmarks"] if b["name"].startswith("Paired/")]
    L = ["## Speed-ups: interleaved pairs", "",
         "Every speed-up on this page comes from `paired_benchmark`: configurations A and B "
         "are solved alternately on their own windows (A B B A …, 3 warm-up pairs, then at "
         "least 31 pairs and 2 s) in one process. The figure is the median of the per-pair "
         "ratios t_A / t_B, with its interquartile range in brackets; A's and B's medians "
         "are context. Rows are scalar residuals (the paper's \"residual elements\").", "",
         "| comparison (B vs A) | window | speed-up of B, median (IQR) | A ms | B ms | "
         "A rows | B rows | rows cut | A variables | B variables | variables cut | pairs |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    head = None
    for b in rows:
        what, fa, fb = fields(b["name"])
        if "error_occurred" in b:
            L.append(f"| {WHAT.get(what, what)} | {fa.get('log', 'bench')} | "
                     f"error: {b.get('error_message', '?')} | | | | | | | | | |")
            continue
        if what == "paper_faithful":
            head = b
        L.append(f"| {WHAT.get(what, what)} | {fa.get('log', 'bench')}, n {fa['n']}, "
                 f"m {fa['m']} | {ratio(b)} | {b['a_median_ms']:.2f} | {b['b_median_ms']:.2f} | "
                 f"{b['a_rows']:.0f} | {b['b_rows']:.0f} | {cut(b['a_rows'], b['b_rows'])} | "
                 f"{b['a_variables']:.0f} | {b['b_variables']:.0f} | "
                 f"{cut(b['a_variables'], b['b_variables'])} | {b['pairs']:.0f} |")
    L.append("")
    if head:
        ok = head["ratio_median"] >= TARGET_SPEEDUP
        L.append(f"Proposed + pruning against paper-faithful at 5 drones × 100 keyframes: "
                 f"{ratio(head)}; target ≥ ×{TARGET_SPEEDUP:.0f}: "
                 f"**{'met' if ok else 'not met'}**.")
        L.append("")
    L.append(f"The paper reports −{100 * PAPER_ROWS_CUT:.1f}% residual elements, "
             f"−{100 * PAPER_VARIABLES_CUT:.0f}% variables and ×{PAPER_SPEEDUP:.2f} "
             "(686.6 → 169.6 ms) for its pruning at 5 drones × 100 keyframes, on its own "
             "flights. \"Paper's pruning\" here is that rule exactly: merged hovering "
             "variables without a span or self-motion limit, ranges between two hovering "
             "drones dropped.")
    L.append("")
    return L


if __name__ == "__main__":
    print("\n".join(section(sys.argv[1] if len(sys.argv) > 1 else "out/benchmarks")))
