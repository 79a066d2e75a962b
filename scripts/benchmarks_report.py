#!/usr/bin/env python3
"""Turns the Google Benchmark JSON of solve_benchmark into docs/benchmarks.md.

    /usr/bin/python3 scripts/benchmarks_report.py [OUT_DIR] [DOCS_DIR]

OUT_DIR (default out/benchmarks) holds solve_benchmark.json (and optionally
factor_benchmark.json, run_conditions.txt); DOCS_DIR (default docs) gets
benchmarks.md and benchmarks_solve_time.png. Needs only the standard library;
the plot is skipped with a warning when matplotlib is missing.
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import paired_report  # noqa: E402
from benchmarks_growth import GROWTH_TEXT, PROFILE_TEXT, fmt, growth_section  # noqa: E402

TARGET_MS = 4.0  # proposed, 5 x 100, quiet 2-core machine (issue 15)
PAPER_TX2_PRUNED_MS = 169.6
PAPER_TX2_UNPRUNED_MS = 686.6


def parse_name(name):
    """'Solve/config:paper/n:5/...' -> ('Solve', {'config': 'paper', 'n': '5', ...})."""
    parts = name.split("/")
    fields = {}
    for p in parts[1:]:
        if ":" in p:
            k, v = p.split(":", 1)
            fields[k] = v
        else:
            fields.setdefault("_", []).append(p)
    return parts[0], fields


def load(path):
    with open(path) as f:
        return json.load(f)


def to_ms(b):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b["real_time"] * scale


def iteration_runs(doc):
    """Rows per benchmark: the per-run rows, else (aggregates only) the median."""
    runs, medians = {}, {}
    for b in doc.get("benchmarks", []):
        if b.get("error_occurred"):
            continue
        name = b.get("run_name", b["name"])
        if b.get("run_type", "iteration") == "iteration":
            runs.setdefault(name, []).append(b)
        elif b.get("aggregate_name") == "median":
            medians.setdefault(name, []).append(b)
    for name, rows in medians.items():
        runs.setdefault(name, rows)
    return runs


def median(values):
    v = sorted(values)
    if not v:
        return float("nan")
    k = len(v) // 2
    return v[k] if len(v) % 2 else 0.5 * (v[k - 1] + v[k])


def merged(runs):
    """One record per benchmark: counters are medians over repetitions."""
    out = {}
    keys = set()
    for r in runs:
        keys.update(k for k, v in r.items() if isinstance(v, (int, float)))
    for k in keys:
        out[k] = median([r[k] for r in runs if k in r])
    out["mean_ms"] = median([to_ms(r) for r in runs])
    out["repetitions"] = len(runs)
    return out


def pct(x):
    return "–" if x is None or math.isnan(x) else f"{100 * x:.0f}%"


class Results:
    def __init__(self, doc):
        self.doc = doc
        self.solve = {}  # key tuple -> record
        self.other = {}  # (kind, fields frozenset) -> record
        for name, runs in iteration_runs(doc).items():
            kind, f = parse_name(name)
            rec = merged(runs)
            rec["name"] = name
            if kind == "Solve":
                key = (f["config"], int(f["n"]), int(f["m"]), f["pruning"], f["start"],
                       f["jac"], f["marg"], f["solver"], f.get("blocks", "single"))
                self.solve[key] = rec
            else:
                self.other.setdefault(kind, []).append((f, rec))

    def proposed(self, n=5, m=100, pruning="on", start="warm", jac="analytic", marg="schur",
                 solver="proposed", blocks="stacked"):
        return self.solve.get(("proposed", n, m, pruning, start, jac, marg, solver, blocks))

    def paper_rules(self, n=5, m=100, start="warm"):
        """The window built by the paper's own keyframe rules (config:paper)."""
        return self.solve.get(("paper", n, m, "off", start, "autodiff", "drop", "paper",
                               "single"))

    def paper(self, n=5, m=100, start="warm"):
        """The paper-faithful baseline: our log and measurements, the original's
        implementation (autodiff, drop, no pruning, its solver settings, one block per
        measurement)."""
        return self.proposed(n, m, "off", start=start, jac="autodiff", marg="drop",
                             solver="paper", blocks="single")

    def sizes(self, kind):
        ns = sorted({k[1] for k in self.solve if k[0] == kind})
        ms = sorted({k[2] for k in self.solve if k[0] == kind})
        return ns, ms


def grid_table(res, pruning, field="median_ms", digits=2):
    ns, ms = res.sizes("proposed")
    lines = ["| drones n \\ keyframes m | " + " | ".join(str(m) for m in ms) + " |",
             "|---|" + "---|" * len(ms)]
    for n in ns:
        cells = []
        for m in ms:
            r = res.proposed(n, m, pruning)
            cells.append(fmt(r.get(field)) if r else "–")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def detail_table(res):
    ns, ms = res.sizes("proposed")
    lines = ["| n | m | pruning | median ms | p90 ms | CPU ms | iterations | residual blocks "
             "(unpruned) | variables (unpruned) | Jacobian | residuals | linear solver | other |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in ns:
        for m in ms:
            for p in ("off", "on"):
                r = res.proposed(n, m, p)
                if not r:
                    continue
                lines.append(
                    f"| {n} | {m} | {p} | {fmt(r['median_ms'])} | {fmt(r['p90_ms'])} | "
                    f"{fmt(r['cpu_median_ms'])} | {fmt(r['iterations'], 1)} | "
                    f"{r['residual_blocks']:.0f} ({r['residual_blocks_unpruned']:.0f}) | "
                    f"{r['variables']:.0f} ({r['variables_unpruned']:.0f}) | "
                    f"{pct(r['jacobian_share'])} | {pct(r['residual_share'])} | "
                    f"{pct(r['linear_share'])} | "
                    f"{pct(r['other_share'] + r.get('build_share', 0))} |")
    return "\n".join(lines)


def paper_settings_on_ours(res, n=5, m=100):
    return res.paper(n, m)


def toggle_rows(res, pruning):
    base = res.proposed(pruning=pruning)
    variants = [
        ("proposed (warm, analytic, schur, persistent problem)", base),
        ("cold start", res.proposed(pruning=pruning, start="cold")),
        ("autodiff factors", res.proposed(pruning=pruning, jac="autodiff")),
        ("drop marginalization", res.proposed(pruning=pruning, marg="drop")),
        ("paper solver settings (rebuilt problem, ≤100 iterations, ftol 1e-8)",
         res.proposed(pruning=pruning, solver="paper")),
        ("one residual block per measurement (no stacking)",
         res.proposed(pruning=pruning, blocks="single")),
    ]
    if pruning == "off":
        variants.append(("paper-faithful: all of the original's choices (autodiff, drop, "
                         "paper solver, one block per measurement)", res.paper()))
    lines = []
    for label, r in variants:
        if not r:
            continue
        ratio = r["median_ms"] / base["median_ms"] if base else float("nan")
        cratio = r["cpu_median_ms"] / base["cpu_median_ms"] if base else float("nan")
        lines.append(
            f"| {pruning} | {label} | {fmt(r['median_ms'])} | ×{fmt(ratio)} | "
            f"{fmt(r['cpu_median_ms'])} | ×{fmt(cratio)} | {fmt(r['iterations'], 1)} | "
            f"{r['residual_blocks']:.0f} | {r['variables']:.0f} | {fmt(r['jacobian_ms'])} | "
            f"{fmt(r['residual_ms'])} | {fmt(r['linear_ms'])} | {fmt(r.get('build_ms', 0))} |")
    return lines


def paper_table(res):
    lines = ["| n | m | baseline | median ms | CPU ms | iterations | residual blocks | "
             "variables | proposed + pruning: median ms | CPU ms | speed-up (wall) | "
             "speed-up (CPU) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    keys = sorted({(k[1], k[2]) for k in res.solve if k[0] == "paper" and k[4] == "warm"} |
                  {(k[1], k[2]) for k in res.solve if k[0] == "proposed" and k[5] == "autodiff"
                   and k[6] == "drop" and k[7] == "paper" and k[3] == "off"
                   and k[4] == "warm" and k[8] == "single"})
    for n, m in keys:
        on = res.proposed(n, m, "on")
        for label, p in (("paper-faithful (same window)", res.paper(n, m)),
                         ("paper's keyframe rules (own window)", res.paper_rules(n, m))):
            if not p:
                continue
            su = p["median_ms"] / on["median_ms"] if on else float("nan")
            suc = p["cpu_median_ms"] / on["cpu_median_ms"] if on else float("nan")
            lines.append(
                f"| {n} | {m} | {label} | {fmt(p['median_ms'])} | {fmt(p['cpu_median_ms'])} | "
                f"{fmt(p['iterations'], 1)} | {p['residual_blocks']:.0f} | "
                f"{p['variables']:.0f} | {fmt(on['median_ms']) if on else '–'} | "
                f"{fmt(on['cpu_median_ms']) if on else '–'} | ×{fmt(su, 2)} | ×{fmt(suc, 2)} |")
    return "\n".join(lines)


def other_tables(res):
    out = []
    marg = {(int(f["n"]), int(f["m"])): r for f, r in res.other.get("Marginalize", [])}
    build = {(int(f["n"]), int(f["m"])): r for f, r in res.other.get("BuildProblem", [])}
    if marg or build:
        out.append("| n | m | marginalization step ms (schur) | factors | removed dim | "
                   "kept dim | problem construction ms | residual blocks |")
        out.append("|---|---|---|---|---|---|---|---|")
        for key in sorted(set(marg) | set(build)):
            a, b = marg.get(key), build.get(key)
            cells = [str(key[0]), str(key[1])]
            cells += ([fmt(a["mean_ms"], 3), f"{a['factors']:.0f}", f"{a['removed_dim']:.0f}",
                       f"{a['kept_dim']:.0f}"] if a else ["–"] * 4)
            cells += ([fmt(b["mean_ms"], 3), f"{b['residual_blocks']:.0f}"] if b else ["–"] * 2)
            out.append("| " + " | ".join(cells) + " |")
    rep = res.other.get("Replay", [])
    if rep:
        out.append("")
        out.append("| replay of five_drone_formation | pruning | log s | wall s | real-time factor "
                   "| process CPU s | CPU-bound real-time factor | solves | median solve ms "
                   "| p90 solve ms |")
        out.append("|---|---|---|---|---|---|---|---|---|---|")
        for f, r in rep:
            out.append(f"| {f.get('config')} | {f.get('pruning')} | {fmt(r['log_duration_s'])} | "
                       f"{fmt(r['wall_s'])} | ×{fmt(r['real_time_factor'], 2)} | "
                       f"{fmt(r.get('cpu_s', float('nan')))} | "
                       f"×{fmt(r.get('cpu_bound_real_time_factor', float('nan')), 2)} | "
                       f"{r['solves']:.0f} | {fmt(r['solve_median_ms'])} | "
                       f"{fmt(r['solve_p90_ms'])} |")
        out.append("")
        out.append("The real-time factor is log duration / wall time. The CPU-bound factor is "
                   "log duration / (process CPU time / 2 cores): what the two cores would reach "
                   "if nothing else ran, an upper bound independent of the machine's load. "
                   "Replayed solve times include waiting for a core.")
    return "\n".join(out)


def plot(res, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import matplotlib.ticker
    except ImportError:
        print("warning: matplotlib missing; no plot written", file=sys.stderr)
        return False
    ns, ms = res.sizes("proposed")
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    from matplotlib.lines import Line2D
    variants = (("pruning on", "-", "o"), ("pruning off", "--", "s"),
                ("paper-faithful", ":", "x"))

    def panel(ax, curves, xs, get, xlabel, title):
        """One colour per value in `curves`, one line style and marker per variant, x over
        `xs`; get(c, x, pruning) with pruning None for paper-faithful. Points: median wall
        time; bars: fastest to p90 of the timed repetitions."""
        for i, c in enumerate(curves):
            color = colors[i % len(colors)]
            for (label, style, marker), pruning in zip(variants, ("on", "off", None)):
                pts = [(x, get(c, x, pruning)) for x in xs]
                pts = [(x, r) for x, r in pts if r]
                if not pts:
                    continue
                x = [p[0] for p in pts]
                med = [p[1]["median_ms"] for p in pts]
                lo = [max(0.0, m - p[1].get("min_ms", m)) for m, p in zip(med, pts)]
                hi = [max(0.0, p[1].get("p90_ms", m) - m) for m, p in zip(med, pts)]
                ax.errorbar(x, med, yerr=[lo, hi], ls=style, marker=marker, color=color,
                            ms=4, capsize=2, elinewidth=0.7)
        ax.axhline(TARGET_MS, color="grey", lw=1.0, ls="-.")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("median solve time, wall [ms]")
        ax.set_yscale("log")
        ax.set_xscale("log")
        ax.set_xticks(xs, [str(x) for x in xs])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.2)
        handles = [Line2D([], [], color=colors[i % len(colors)], lw=2, label=f"{c[0]} = {c[1]}")
                   for i, c in enumerate(curves)]
        handles += [Line2D([], [], color="black", ls=st, marker=mk, label=lb)
                    for lb, st, mk in variants]
        handles += [Line2D([], [], color="grey", ls="-.",
                           label=f"target: {TARGET_MS:g} ms (5 drones × 100 keyframes)"),
                    Line2D([], [], color="black", marker="|", ms=10, ls="",
                           label="bars: fastest to p90 of the repetitions")]
        ax.legend(handles=handles, fontsize=6)

    def by_n(c, m, pruning):
        n = c[1]
        return res.paper(n, m) if pruning is None else res.proposed(n, m, pruning)

    def by_m(c, n, pruning):
        m = c[1]
        return res.paper(n, m) if pruning is None else res.proposed(n, m, pruning)

    panel(a, [("n", n) for n in ns], ms, by_n, "keyframes in the window m",
          "Solve time vs window size")
    panel(b, [("m", m) for m in ms], ns, by_m, "drones n", "Solve time vs drone count")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return True


LATENCY_HEADING = "## Compute latency in the real-time stream"
# From build/benchmarks/limit_benchmark, kept like the latency section.
LIMIT_HEADING = "## Physical limit of the linear solve"


def kept_section(path, heading):
    """The section under `heading` of the page being replaced: it comes from
    scripts/latency-table.sh or limit_benchmark, not from the benchmark JSON, so it
    is carried over."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        lines = f.read().splitlines()
    if heading not in lines:
        return []
    start = lines.index(heading)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")),
               len(lines))
    section = lines[start:end]
    while section and not section[-1].strip():
        section.pop()  # one blank line after it, however many it had
    return section + [""]


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else "out/benchmarks"
    docs = sys.argv[2] if len(sys.argv) > 2 else "docs"
    src = os.path.join(out_dir, "solve_benchmark.json")
    doc = load(src)
    res = Results(doc)
    ctx = doc.get("context", {})
    conditions = ""
    cond_path = os.path.join(out_dir, "run_conditions.txt")
    if os.path.exists(cond_path):
        with open(cond_path) as f:
            conditions = f.read().strip()

    png = os.path.join(docs, "benchmarks_solve_time.png")
    have_plot = plot(res, png)

    head = res.proposed(5, 100, "on")
    head_off = res.proposed(5, 100, "off")
    pap = res.paper(5, 100)
    pap_rules = res.paper_rules(5, 100)
    L = []
    L.append("# Benchmarks")
    L.append("")
    L.append("<!-- Generated by scripts/benchmarks_report.py from out/benchmarks/"
             "solve_benchmark.json; edit the script, not this file. -->")
    L.append("")
    L.append("Solve time of one sliding window of the relative state estimator, over the "
             "number of drones n and of keyframes m, with the \"paper-faithful\" configuration "
             "measured in the same process as the baseline.")
    L.append("")
    L.append("## How to run")
    L.append("")
    L.append("```sh")
    L.append("cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release")
    L.append("cmake --build build --target solve_benchmark factor_benchmark")
    L.append("bash scripts/run-benchmarks.sh build   # JSON to out/benchmarks/, regenerates "
             "this page")
    L.append("```")
    L.append("")
    L.append("`make bench` does the same through `scripts/dev.sh` (it also installs the "
             "dependencies and builds everything). Extra arguments go to the benchmark "
             "programs; `--full_grid` (solve_benchmark only) registers every combination of "
             "n ∈ {2, 3, 5, 8, 10}, m ∈ {20, 50, 100}, pruning off/on, warm/cold start, "
             "analytic/autodiff factors, schur/drop marginalization, proposed/paper solver "
             "settings and stacked/single residual blocks (about 1000 benchmarks; filling each distinct window takes a replay), "
             "to be narrowed with `--benchmark_filter`:")
    L.append("")
    L.append("```sh")
    L.append("# every toggle at 8 drones x 50 keyframes")
    L.append("BENCHMARKS=solve_benchmark bash scripts/run-benchmarks.sh build --full_grid \\")
    L.append("    --benchmark_filter='Solve/config:proposed/n:8/m:50/'")
    L.append("# cold starts over the whole grid, pruning on")
    L.append("build/benchmarks/solve_benchmark --full_grid \\")
    L.append("    --benchmark_filter='Solve/config:proposed/.*/pruning:on/start:cold/"
             "jac:analytic/marg:schur/solver:proposed'")
    L.append("```")
    L.append("")
    L.append("A filtered run overwrites out/benchmarks/solve_benchmark.json and so this page.")
    L.append("")
    L.append("## Method")
    L.append("")
    L.append("- **Data.** `BenchScenario(n)` (benchmarks/window_fixture.cc), simulated with "
             "seed 42: homes 3 m apart on a ring, each drone flying 1.4 m square laps around "
             "its home facing the others; drone 0 and the odd drones keep moving, the other "
             "even drones stop 6 s at every corner (so about half the swarm hovers at any "
             "time). VIO frames keep the true yaw so that the paper's small-yaw "
             "initialization works too, and the logs have no UWB outliers or false-positive "
             "detections: with them the paper-faithful configuration (no robust losses, no "
             "gates) keeps dropping drones and never fills a window with all of them. Solve "
             "time, not accuracy, is measured here. The replay benchmark uses the built-in "
             "`five_drone_formation` (seed 42, comm model on).")
    L.append("- **Window.** The log is replayed into one `SwarmEstimator` (drone 0's view, "
             "every broadcast delivered at once) with `window_size = m` until the window "
             "holds m keyframes with every drone initialized. The last solve of that replay "
             "is the one benchmarked.")
    L.append("- **Warm start** restores, before every timed solve, the values the estimator "
             "started that solve from: the previous solution plus the new keyframe's "
             "alignment-predicted poses. **Cold start** restores every free variable to its "
             "alignment prediction (alignment before that solve ∘ the drone's VIO at the "
             "variable's keyframe): the window's own refinement forgotten.")
    L.append("- **Timing.** Wall time of `SlidingWindowGraph::Solve` (what `SolveNow` runs), "
             "Ceres on 2 threads, repeated for ≥ 0.5 s. `median_ms` is the median over "
             "those solves. Jacobian, residual and linear-solver times are Ceres' own "
             "(`Solver::Summary`); \"other\" is the rest of the wall time: Ceres' "
             "preprocessing (building the reduced program and the sparse structure, "
             "ordering), trust-region bookkeeping and, when the problem is rebuilt, its "
             "construction.")
    L.append("- **Proposed solver settings** (`solver:proposed`): Levenberg–Marquardt, the "
             "Ceres problem kept between solves, ≤ 10 iterations, no Jacobi scaling, and the "
             "early stop: a step that lowers the cost by less than 1% of it ends the solve "
             "and is kept (`estimator.solver.early_stop_decrease`; Ceres' function tolerance "
             "would reject it). Warm-started, the benchmark windows then take one step.")
    L.append("- **Paper-faithful** (the in-run baseline that ratios are taken against) is the "
             "original's implementation on the same log and measurements: autodiff residuals, "
             "drop marginalization, no pruning, the paper's solver settings (the problem "
             "rebuilt on every solve, ≤ 100 iterations, function tolerance 1e-8) and one "
             "residual block per measurement (`jac:autodiff/marg:drop/pruning:off/"
             "solver:paper/blocks:single`). `solver:paper` alone isolates the solver part. "
             "**Paper's keyframe rules** (`config:paper`, `apps::PaperEstimatorOptions()`) "
             "also builds its own window: keyframes only on drone 0's motion, no "
             "intermediate measurements, no robust losses or gates. It holds fewer "
             "measurements per keyframe than ours (see the residual counts), so it is a "
             "different problem, reported for reference.")
    L.append("- **Stacking** (`blocks:stacked`, the default): all ranges and detections "
             "between the same two variables form one residual block "
             "(factors/stacked_factor.h), each keeping its own robust loss; `blocks:single` "
             "is one block per measurement.")
    L.append("")
    L.append("## Run conditions")
    L.append("")
    L.append(f"- Date: {ctx.get('date', '?')}; host: {ctx.get('host_name', '?')}; "
             f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz. "
             f"(Google Benchmark reports its own library as a "
             f"{ctx.get('library_build_type', '?')} build: that is the distribution's "
             "package, not our code.)")
    L.append(f"- Load average when solve_benchmark started: {ctx.get('load_average', '?')}.")
    if conditions:
        for line in conditions.splitlines():
            L.append(f"- {line}")
    L.append("- With a load average above the CPU count, other jobs shared the cores: wall "
             "times are inflated and noisy. \"CPU ms\" is the process CPU time of one solve "
             "(Ceres' two threads summed), which depends less on the load. Where CPU ≈ wall, "
             "the second Ceres thread added little (it only parallelizes the residual and "
             "Jacobian evaluation). Ratios within one run are more trustworthy than absolute "
             "numbers; cells can move by ×2 between runs on a loaded machine.")
    L.append("")
    L.append("## Headline: 5 drones × 100 keyframes")
    L.append("")
    ours = paper_settings_on_ours(res)
    if head:
        ok = head["median_ms"] <= TARGET_MS
        L.append(f"- Proposed, pruning on: median **{fmt(head['median_ms'])} ms** wall, "
                 f"{fmt(head['cpu_median_ms'])} ms CPU (fastest {fmt(head['min_ms'])} ms, "
                 f"p90 {fmt(head['p90_ms'])} ms; {fmt(head['iterations'], 1)} iterations, "
                 f"{head['residual_blocks']:.0f} residual blocks, {head['variables']:.0f} "
                 f"variables). Target ≤ {TARGET_MS:.0f} ms (median wall): "
                 f"**{'met' if ok else 'not met'}** in this run.")
    if head_off:
        L.append(f"- Proposed, pruning off: median {fmt(head_off['median_ms'])} ms wall, "
                 f"{fmt(head_off['cpu_median_ms'])} ms CPU "
                 f"({head_off['residual_blocks']:.0f} residual blocks, "
                 f"{head_off['variables']:.0f} variables).")
    for label, p in (("Paper-faithful (same window: autodiff, drop, no pruning, paper "
                      "solver, one block per measurement)", pap),
                     ("Paper's keyframe rules (its own, smaller window; reference only)",
                      pap_rules)):
        if not (p and head):
            continue
        # Speed-ups come only from the interleaved pairs (paired_report.py):
        # these two were timed minutes apart.
        L.append(f"- {label}, same run: median {fmt(p['median_ms'])} ms wall, "
                 f"{fmt(p['cpu_median_ms'])} ms CPU ({fmt(p['iterations'], 1)} iterations, "
                 f"{p['residual_blocks']:.0f} residual blocks, {p['variables']:.0f} variables). "
                 "Its speed-up: the interleaved pairs below.")
    L.append(f"- For reference, the paper reports {PAPER_TX2_PRUNED_MS} ms with and "
             f"{PAPER_TX2_UNPRUNED_MS} ms without pruning for 5 drones × 100 keyframes on a "
             "Jetson TX2 (a different machine, data and implementation: not comparable "
             "one-to-one).")
    L.append("")
    L.extend(paired_report.section(out_dir))
    if have_plot:
        L.append("![Median solve time vs window size and drone count]"
                 "(benchmarks_solve_time.png)")
        L.append("")
        L.append("Wall-time medians, log-log axes; colour: the drone count n (left) or the "
                 "window size m (right). Solid circles: pruning on; dashed squares: pruning off; "
                 "dotted crosses: paper-faithful. Bars run from the fastest to the p90 of the "
                 f"timed repetitions of each solve; the dash-dotted grey line is the {TARGET_MS:g} ms "
                 "target (set for 5 drones × 100 keyframes).")
        L.append("")
    L.append("## Solve time, proposed configuration")
    L.append("")
    for p, label in (("on", "Pruning on"), ("off", "Pruning off")):
        L.append(f"{label}, median wall ms:")
        L.append("")
        L.append(grid_table(res, p))
        L.append("")
        L.append(f"{label}, median CPU ms:")
        L.append("")
        L.append(grid_table(res, p, "cpu_median_ms"))
        L.append("")
    L.append("### Details")
    L.append("")
    L.append("Shares are of the solve's wall time. Unpruned counts are what the same window "
             "would hold without hover pruning.")
    L.append("")
    L.append(detail_table(res))
    L.append("")
    L.append("## Toggles at 5 drones × 100 keyframes")
    L.append("")
    L.append("Each row changes one thing against the proposed configuration (ratio > 1: "
             "slower).")
    L.append("")
    L.append("| pruning | variant | median ms | vs proposed | CPU ms | vs proposed | iterations "
             "| residual blocks | variables | Jacobian ms | residual ms | linear solver ms | "
             "build ms |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    L.extend(toggle_rows(res, "on"))
    L.extend(toggle_rows(res, "off"))
    L.append("")
    L.append("## In-run baseline: paper-faithful configuration")
    L.append("")
    L.append(paper_table(res))
    pc = res.paper_rules(5, 100, "cold")
    if pc:
        L.append("")
        L.append(f"Paper's keyframe rules at 5 × 100 from a cold start: {fmt(pc['median_ms'])} ms, "
                 f"{fmt(pc['iterations'], 1)} iterations.")
    L.append("")
    L.append("## How the cost grows")
    L.append("")
    L.append("Exponents are least-squares slopes of log(median time) against log(m) or "
             "log(n): 1 is linear, 2 quadratic.")
    L.append("")
    L.append(growth_section(res))
    L.append("")
    L.append(GROWTH_TEXT)
    L.append("")
    L.append(PROFILE_TEXT)
    L.append("")
    L.append("## Other per-keyframe costs")
    L.append("")
    L.append("Marginalization: the oldest variable of every drone eliminated (Schur "
             "complement) from all factors touching them, views built included. Problem "
             "construction: a fresh `ceres::Problem` built from the window (pruning on), "
             "as `reuse_problem: false` does before every solve.")
    L.append("")
    L.append(other_tables(res))
    L.append("")
    fb = os.path.join(out_dir, "factor_benchmark.json")
    if os.path.exists(fb):
        L.append("## Factor evaluation (factor_benchmark)")
        L.append("")
        L.append("| factor | mode | what | ns per Evaluate |")
        L.append("|---|---|---|---|")
        for name, runs in iteration_runs(load(fb)).items():
            parts = name.split("/")
            r = merged(runs)
            if len(parts) == 3:
                L.append(f"| {parts[0]} | {parts[1]} | {parts[2]} | {fmt(r['mean_ms'] * 1e6)} |")
        L.append("")
    L.extend(kept_section(os.path.join(docs, "benchmarks.md"), LIMIT_HEADING))
    L.extend(kept_section(os.path.join(docs, "benchmarks.md"), LATENCY_HEADING))
    with open(os.path.join(docs, "benchmarks.md"), "w") as f:
        f.write("\n".join(L).rstrip() + "\n")
    print(f"wrote {os.path.join(docs, 'benchmarks.md')}" + (f" and {png}" if have_plot else ""))


if __name__ == "__main__":
    main()
