"""The paper's Fig. 3 (position tracking error) and the barrier usage, from ``helictl.run``.

Flies the paper's Section 5 scenario (the BLF controller and the quadratic baseline) and
draws, with matplotlib, the position error e1 = P - P_d of each controller and the barrier
usage |e|/kb of every constrained error (1 is the barrier) of each:

    python examples/python/paper.py --out figures/

``paper.ipynb`` beside this file draws the same figures in a notebook from these functions.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Optional

import matplotlib

import helictl

AXES = ["x", "y", "z"]
USAGE = [f"usage_e{j}{a}" for j in range(1, 5) for a in AXES] + ["usage_e5", "usage_e6"]


def fly(horizon_s: Optional[float] = None) -> helictl.Runs:
    """The paper's runs (optionally over a shorter horizon)."""
    scenario = helictl.Scenario.paper()
    if horizon_s is not None:
        scenario.set("simulation.horizon_s", horizon_s)
    return helictl.run(scenario)


def plot_position_error(runs: helictl.Runs):
    """Fig. 3: e1 = P - P_d per axis, both controllers."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 6))
    for name, run in runs.items():
        ts = run.timeseries
        for ax, a in zip(axes, AXES):
            ax.plot(ts["t_s"], ts[f"e1{a}_m"], label=name)
            ax.set_ylabel(f"e1 {a} [m]")
    axes[-1].set_xlabel("t [s]")
    axes[0].legend()
    axes[0].set_title("Position tracking error (Fig. 3)")
    fig.tight_layout()
    return fig


def plot_barrier_usage(runs: helictl.Runs):
    """Peak barrier usage |e|/kb along the run, each controller: below 1 is inside."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, run in runs.items():
        ts = run.timeseries
        ax.plot(ts["t_s"], ts[USAGE].max(axis=1), label=f"{name} (max {run.metrics['max_usage']:.2f})")
    ax.axhline(1.0, color="k", linestyle="--", linewidth=1, label="barrier")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("max |e|/kb")
    ax.set_yscale("log")
    ax.legend()
    ax.set_title("Barrier usage of every constrained error")
    fig.tight_layout()
    return fig


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("figures"))
    p.add_argument("--horizon", type=float, help="seconds to fly (default: the paper's 60)")
    a = p.parse_args(argv)
    matplotlib.use("Agg")
    runs = fly(a.horizon)
    a.out.mkdir(parents=True, exist_ok=True)
    for name, fig in [("fig03_position_error", plot_position_error(runs)),
                      ("barrier_usage", plot_barrier_usage(runs))]:
        fig.savefig(a.out / f"{name}.png", dpi=120)
        print(f"wrote {a.out / name}.png")
    for v in runs.verdicts:
        print(f"[{v['verdict']}] {v['claim']}")


if __name__ == "__main__":
    main()
