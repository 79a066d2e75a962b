"""Plots for `swarmfuse demo`: errors over time, estimate vs truth, relative
trajectories.

Run with Debian's /usr/bin/python3 (numpy, pandas, matplotlib):
    /usr/bin/python3 scripts/plot_demo.py out/demo [--docs DIR]

Reads, per scenario, log/ and each configuration's estimates_*.csv and
errors.csv (`eval --errors`: the error of every scored sample, estimate ⊟
truth, in the observer's yaw-aligned frame). The truth drawn is the one eval
scored against (estimate − error), not an interpolation of its own. Writes
<scenario>_error_over_time.png, <scenario>_estimate_vs_truth.png and
<scenario>_relative_trajectories.png into the demo directory; with --docs
also copies the two-drone and five-drone error plots there.
"""
import argparse
import pathlib
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

SCENARIOS = ["two_drone_aggressive", "three_drone", "five_drone_formation"]
CONFIGS = [("proposed", "proposed"), ("no_uwb", "without UWB"),
           ("no_detection", "without detection")]


def load(root, scenario, config):
    """Real-time estimates of every observer joined with their errors."""
    res = root / scenario / config
    if not (res / "errors.csv").exists():
        return None
    err = pd.read_csv(res / "errors.csv")
    err = err[err.stream == "realtime"]
    est = pd.concat([pd.read_csv(p) for p in sorted(res.glob("estimates_*.csv"))])
    est = est[est.kind == "prediction"]
    df = err.merge(est, on=["t", "observer", "target"], how="inner", validate="one_to_one")
    for c in "xyz":
        df["truth_" + c] = df[c] - df["err_" + c + "_m"]
    df["truth_yaw"] = df.yaw - np.radians(df.err_yaw_deg)
    return df


def log_start(root, scenario):
    vio = pd.read_csv(root / scenario / "log" / "vio.csv", usecols=["t"])
    return vio.t.min()


def rms_over_pairs(df, t0, column):
    g = df.assign(bin=((df.t - t0) * 10).round() / 10).groupby("bin")[column]
    return g.apply(lambda e: float(np.sqrt(np.mean(e ** 2))))


def plot_errors(root, scenario, t0):
    """Per-pair position and yaw error over time (proposed), and the RMS over
    pairs of each configuration."""
    dfs = {c: load(root, scenario, c) for c, _ in CONFIGS}
    df = dfs["proposed"]
    fig, axes = plt.subplots(2, 2, figsize=(14, 6.5), sharex=True)
    pairs = list(df.groupby(["observer", "target"]))
    cmap = plt.get_cmap("tab20" if len(pairs) > 10 else "tab10")
    for n, ((k, i), g) in enumerate(pairs):
        kw = dict(lw=0.7, alpha=0.8, color=cmap(n % cmap.N), label=f"{k}→{i}")
        axes[0][0].plot(g.t - t0, g.err_pos_m, **kw)
        axes[1][0].plot(g.t - t0, g.err_yaw_deg, **kw)
    axes[0][0].set_ylabel("position error ‖p̂ − p‖ [m]")
    axes[1][0].set_ylabel("yaw error, wrapped to ±180° [deg]")
    axes[0][0].set_title(f"{scenario}, proposed: each pair observer→target", fontsize=10)
    axes[0][0].legend(fontsize=7, ncol=2 if len(pairs) <= 6 else 4, title="pair", title_fontsize=7)
    for (config, title), style in zip(CONFIGS, ["-", "--", ":"]):
        d = dfs.get(config)
        if d is None:
            continue
        pos, yaw = rms_over_pairs(d, t0, "err_pos_m"), rms_over_pairs(d, t0, "err_yaw_deg")
        rmse = float(np.sqrt(np.mean(d.err_pos_m ** 2)))
        axes[0][1].plot(pos.index, pos.values, style, lw=1.2, label=f"{title} (RMSE {rmse:.3f} m)")
        axes[1][1].plot(yaw.index, yaw.values, style, lw=1.2, label=title)
    axes[0][1].set_ylabel("RMS over pairs, per 0.1 s [m]")
    axes[1][1].set_ylabel("RMS yaw error over pairs [deg]")
    axes[0][1].set_title(f"{scenario}: RMS over all pairs, by configuration", fontsize=10)
    axes[0][1].legend(fontsize=8)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time since log start [s]")
    fig.tight_layout()
    path = root / f"{scenario}_error_over_time.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def plot_estimate_vs_truth(root, scenario, t0):
    """Drone 0's estimate of each other drone against the truth; yaw unwrapped
    (the truth unwrapped in time, the estimate as truth + wrapped error)."""
    df = load(root, scenario, "proposed")
    df = df[df.observer == 0]
    targets = sorted(df.target.unique())
    fig, axes = plt.subplots(len(targets), 4, figsize=(14, 2.6 * len(targets)), squeeze=False,
                             sharex=True)
    for row, tgt in enumerate(targets):
        e = df[df.target == tgt].sort_values("t")
        truth_yaw = np.degrees(np.unwrap(e.truth_yaw.values))
        panels = [("x", e.truth_x, e.x, "m"), ("y", e.truth_y, e.y, "m"), ("z", e.truth_z, e.z, "m"),
                  ("yaw (unwrapped)", truth_yaw, truth_yaw + e.err_yaw_deg.values, "deg")]
        for col, (name, truth, value, unit) in enumerate(panels):
            ax = axes[row][col]
            ax.plot(e.t - t0, truth, "k-", lw=1, label="truth")
            ax.plot(e.t - t0, value, "r-", lw=0.8, label="estimate")
            ax.set_title(f"drone 0 → drone {tgt}: {name}", fontsize=9)
            ax.set_ylabel(f"{name.split()[0]} [{unit}]")
            ax.grid(True, alpha=0.3)
            if row == len(targets) - 1:
                ax.set_xlabel("time since log start [s]")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(root / f"{scenario}_estimate_vs_truth.png", dpi=80)
    plt.close(fig)


def plot_trajectories(root, scenario):
    df = load(root, scenario, "proposed")
    df = df[df.observer == 0]
    fig, ax = plt.subplots(figsize=(6, 6))
    for n, tgt in enumerate(sorted(df.target.unique())):
        e = df[df.target == tgt].sort_values("t")
        color = plt.get_cmap("tab10")(n)
        ax.plot(e.truth_x, e.truth_y, "-", color="black", lw=1,
                label="truth" if n == 0 else None)
        ax.plot(e.x, e.y, "-", color=color, lw=0.8, label=f"drone {tgt}, estimate")
    ax.plot([0], [0], "k^", ms=10, label="drone 0 (origin)")
    ax.set_aspect("equal")
    ax.set_xlabel("x in drone 0's yaw-aligned frame [m]")
    ax.set_ylabel("y in drone 0's yaw-aligned frame [m]")
    ax.set_title(f"{scenario}: where drone 0 sees the others")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(root / f"{scenario}_relative_trajectories.png", dpi=80)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default="out/demo")
    ap.add_argument("--docs", help="also copy the error-over-time plots into this directory")
    args = ap.parse_args()
    root = pathlib.Path(args.root)
    for scenario in SCENARIOS:
        if not (root / scenario / "proposed" / "errors.csv").exists():
            continue
        t0 = log_start(root, scenario)
        path = plot_errors(root, scenario, t0)
        plot_estimate_vs_truth(root, scenario, t0)
        plot_trajectories(root, scenario)
        if args.docs and scenario != "three_drone":
            shutil.copy(path, pathlib.Path(args.docs) / f"demo_{path.name}")
    print(f"plots written to {root}")


if __name__ == "__main__":
    main()
