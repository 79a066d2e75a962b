#!/usr/bin/env python3
"""How the solve cost grows with n and m, for docs/benchmarks.md.

benchmarks_report.py imports it: the growth exponents, the cost per residual
block and per variable, the largest swarm that keeps up in real time, and the
fixed prose of that section. Standard library only.
"""

import math

# Keyframe rate while flying (td1 0.2 m at about 1 m/s; docs/experiments.md).
KEYFRAMES_PER_S = 5.0


def fmt(x, digits=2):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if abs(x) >= 100:
        return f"{x:.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.{digits}f}"


def slope(xs, ys):
    """Least-squares slope of log y against log x (the growth exponent)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx else float("nan")


def growth_section(res):
    ns, ms = res.sizes("proposed")
    out = []
    out.append("| pruning | exponent in m (per n: " + ", ".join(str(n) for n in ns) +
               ") | exponent in n (per m: " + ", ".join(str(m) for m in ms) + ") |")
    out.append("|---|---|---|")
    for p in ("off", "on"):
        em, en = [], []
        for n in ns:
            rows = [(m, res.proposed(n, m, p)) for m in ms]
            rows = [(m, r["median_ms"]) for m, r in rows if r]
            em.append(fmt(slope([x for x, _ in rows], [y for _, y in rows])))
        for m in ms:
            rows = [(n, res.proposed(n, m, p)) for n in ns]
            rows = [(n, r["median_ms"]) for n, r in rows if r]
            en.append(fmt(slope([x for x, _ in rows], [y for _, y in rows])))
        out.append(f"| {p} | " + ", ".join(em) + " | " + ", ".join(en) + " |")
    # The sizes themselves, which set the cost.
    out.append("")
    out.append("| quantity (pruning off) | exponent in m (n = 5) | exponent in n (m = 100) |")
    out.append("|---|---|---|")
    for field in ("residual_blocks", "variables", "iterations"):
        rm = [(m, res.proposed(5, m, "off")) for m in ms]
        rm = [(m, r[field]) for m, r in rm if r]
        rn = [(n, res.proposed(n, 100, "off")) for n in ns]
        rn = [(n, r[field]) for n, r in rn if r]
        out.append(f"| {field} | {fmt(slope(*zip(*rm)) if len(rm) > 1 else float('nan'))} | "
                   f"{fmt(slope(*zip(*rn)) if len(rn) > 1 else float('nan'))} |")
    # Time per residual block: flat means the cost follows the problem size.
    out.append("")
    out.extend(per_cell_table(res, ns, ms, "Median solve time per residual block (µs), pruning off:",
                              lambda r: 1e3 * r["median_ms"] / r["residual_blocks"]))
    # Per residual block and per evaluation pass (iterations + 1): removes the
    # iteration count, which varies from window to window.
    out.append("")
    out.extend(per_cell_table(
        res, ns, ms, "Median CPU time per residual block and per evaluation pass "
        "(µs; passes = iterations + 1), pruning off:",
        lambda r: 1e3 * r["cpu_median_ms"] / r["residual_blocks"] / (r["iterations"] + 1)))
    out.append("")
    out.extend(per_cell_table(res, ns, ms, "Median solve time per free variable (µs), pruning off:",
                              lambda r: 1e3 * r["median_ms"] / r["variables"]
                              if r["variables"] else None))
    out.append("")
    out.extend(realtime_lines(res, ns, ms))
    return "\n".join(out)


def per_cell_table(res, ns, ms, title, value):
    """`title`, then an n × m table of value(cell) over the pruning-off cells."""
    lines = [title, "", "| n \\ m | " + " | ".join(str(m) for m in ms) + " |",
             "|---|" + "---|" * len(ms)]
    for n in ns:
        cells = []
        for m in ms:
            r = res.proposed(n, m, "off")
            v = value(r) if r else None
            cells.append(fmt(v) if v is not None else "–")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return lines


def realtime_lines(res, ns, ms):
    """The largest swarm whose solve keeps up with the keyframes, per window."""
    out = [f"**Real time on this machine.** While drones fly, keyframes come up to "
           f"{KEYFRAMES_PER_S:g} a second, so a solve (2 Ceres threads) must end within "
           f"{1e3 / KEYFRAMES_PER_S:.0f} ms. The largest n of the grid whose p90 solve "
           "does, per window size (pruning on):", ""]
    out.append("| keyframes m | largest n with p90 ≤ "
               f"{1e3 / KEYFRAMES_PER_S:.0f} ms | its median / p90 ms | next n: median / p90 ms |")
    out.append("|---|---|---|---|")
    for m in ms:
        fits = [n for n in ns if res.proposed(n, m, "on") and
                res.proposed(n, m, "on")["p90_ms"] <= 1e3 / KEYFRAMES_PER_S]
        best = max(fits) if fits else None
        over = [n for n in ns if best is None or n > best]
        cell = "–"
        if best is not None:
            r = res.proposed(best, m, "on")
            cell = f"{fmt(r['median_ms'])} / {fmt(r['p90_ms'])}"
        nxt = "none in the grid"
        if over and res.proposed(over[0], m, "on"):
            r = res.proposed(over[0], m, "on")
            nxt = f"n = {over[0]}: {fmt(r['median_ms'])} / {fmt(r['p90_ms'])}"
        out.append(f"| {m} | {best if best is not None else 'none'} | {cell} | {nxt} |")
    out.append("")
    # Beyond the grid: the exponent in n of each m, from its largest n.
    for m in ms:
        pts = [(n, res.proposed(n, m, "on")) for n in ns]
        pts = [(n, r["median_ms"]) for n, r in pts if r]
        if len(pts) < 3:
            continue
        e = slope([x for x, _ in pts], [y for _, y in pts])
        n_top, t_top = pts[-1]
        if e > 0 and t_top > 0:
            n_max = n_top * (1e3 / KEYFRAMES_PER_S / t_top) ** (1.0 / e)
            out.append(f"- m = {m}: the median reaches {1e3 / KEYFRAMES_PER_S:.0f} ms at "
                       f"n ≈ {n_max:.0f}, extrapolated from n = {n_top} ({fmt(t_top)} ms) "
                       f"with the exponent in n, {fmt(e)}.")
    out.append("")
    out.append("The frontend (detector and trackers) needs the drone's CPU too "
               "(docs/frontend.md), so on a 2-core drone these are upper bounds.")
    return out


GROWTH_TEXT = """\
Why: a window of m keyframes holds about n·m pose variables (4 each) and,
per keyframe, one VIO-motion factor per drone plus, per drone pair
(n(n−1)/2 pairs), one measurement stack holding up to 4 ranges and the
detections both ways. The pairs dominate the block count for n ≥ 3, so
residual blocks (and rows) grow about linearly in m and quadratically in n.
The Jacobian and residual evaluations are linear in the rows and blocks. The normal equations are a banded block matrix (each drone's
variables chain through time, and every keyframe couples all n drones), so
the sparse Cholesky costs about m·n³ in the worst case, but with 4×4 blocks
and n ≤ 10 it is small next to the evaluation. Expect time ∝ m (exponent ≈ 1
in m) and ≈ n² (exponent ≈ 2 in n) as long as the iteration count stays
about the same. The residual-block counts above follow this closely. The
time exponents scatter more: the warm-started solve takes one step on most
windows (the early stop) and more on some, and load from other jobs moves single cells; the
per-block, per-pass table separates the cost of the problem size from both.
Hover pruning removes variables and the ranges between two hovering drones,
so its gain grows with the share of hovering drones in the window."""


PROFILE_TEXT = """\
### Where the time goes (perf snapshots, 2026-12-14)

Not regenerated. Before stacking, a `perf record` of the 5 × 100, pruning-on,
warm solve (5751 residual blocks, 266 variables) spent ≈ 49 % in residual and
Jacobian evaluation, and only two fifths of that in our factor math: the rest
was Ceres' per-residual-block work (`ResidualBlock::Evaluate`,
`BlockEvaluatePreparer`, the Jacobian writer, the NaN checks), about 1 µs per
block per pass against ≈ 60 ns of math for a 1-D range. Hence the measurement
stacks: every range and detection between the same two variables in one
block (`PairStackFactor`, factors/pair_stack_factor.h), 5751 → 1165 blocks
at 5 × 100, each measurement keeping its own robust loss.

With stacks (same window, load ≈ 3.5): `PairStackFactor::Evaluate` with its
range and detection kernels ≈ 12 %, the in-block robust losses
(`RobustifyPart`, `log`, the loss objects) ≈ 15 %, the remaining Ceres
evaluation machinery ≈ 15 %, `sincos` 3 % (one pair per stack, through a
two-entry cache); forming JᵀJ (`InnerProductComputer`) ≈ 7 %, CHOLMOD
factorization and ordering ≈ 8 %, Jacobi scaling and the trust-region
products ≈ 7 %. Two Ceres threads do not pay at this size (an earlier
experiment: one thread 8.1 ms against 8.9 ms with two); EIGEN_SPARSE and
CX_SPARSE are no faster than SuiteSparse.

2026-12-25, same window (1302 blocks, 364 variables), quiet machine. The
solve took two successful steps and a third, rejected by Ceres' function
tolerance: three Jacobian passes, three residual passes, three linear solves.
Ceres evaluates the Jacobian again after every successful step, also after
the last one. From the step costs of that solve (second step: 0.7% of the
first's decrease) came the early stop, which keeps the first step and ends
the solve there: one linear solve, two Jacobian passes and one residual pass.
Per solve, about 0.33 ms is Ceres' fixed work (the reduced program, the JᵀJ
structure with its sort of product terms, CHOLMOD's AMD ordering and symbolic
analysis), about 0.5 ms each linear solve, about 0.4 ms each Jacobian pass.
In our factor code, the robust loss per measurement (a virtual call, a
division chain and, for Cauchy, a `log`) cost as much as the kernels; it is
now inline (`InlineLoss`, bit-identical to Ceres' losses), which saved 2–3%.
The rest of the evaluation is the arithmetic of ~5000 measurements and
Ceres' ≈ 0.1 µs per block per pass."""
