"""What the Python package costs against the command line, measured side by side.

    python python/benches/speed.py [--cli target/release/helictl] [--repeat 5]

Prints, for the paper scenario: `helictl.run` against `helictl run --no-plots` (medians of
`--repeat` runs each, interleaved), `helictl.montecarlo` against `helictl montecarlo`
(runs per minute on all cores), and the cost of one evaluation of a controller written in
Python (a no-op one, and feedback linearization through `helictl.linearize`). The README's
Python numbers come from this script.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import helictl

REPO = Path(__file__).resolve().parents[2]


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def cli_run(cli: Path, out: Path) -> None:
    subprocess.run([str(cli), "run", "--no-plots", "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL)


def single_run(cli: Path, repeat: int) -> None:
    scenario = helictl.Scenario.paper()
    py, sh = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            sh.append(timed(lambda: cli_run(cli, Path(tmp) / f"cli-{i}")))
            py.append(timed(lambda: helictl.run(scenario)))
    p, c = statistics.median(py), statistics.median(sh)
    print(f"paper scenario, one run of both controllers: helictl.run {p * 1e3:.0f} ms, "
          f"`helictl run --no-plots` {c * 1e3:.0f} ms (ratio {p / c:.2f})")


def montecarlo(cli: Path, runs: int) -> None:
    path = helictl.bundled_scenario("montecarlo-paper")
    with tempfile.TemporaryDirectory() as tmp:
        c = timed(lambda: subprocess.run(
            [str(cli), "montecarlo", path, "--runs", str(runs), "--seed", "1", "--out",
             str(Path(tmp) / "cli")], check=True, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL))
        p = timed(lambda: helictl.montecarlo(path, runs, seed=1))
    rate = lambda s: 2 * runs / s * 60
    print(f"Monte Carlo, {runs} runs x 2 controllers: helictl.montecarlo {rate(p):.0f} "
          f"controller runs/min, `helictl montecarlo` {rate(c):.0f} (ratio {c / p:.2f})")


class Nothing:
    """Holds hover thrust and no torque: the cost of the call itself."""

    def __init__(self):
        self.calls = 0

    def initial_state(self):
        return []

    def evaluate(self, t, m, r, x):
        self.calls += 1
        return [0.0, 0.0, 0.0, 0.0], []


class Linearizing(Nothing):
    """Feedback linearization with poles at -1.5/s, in numpy."""

    def __init__(self, scenario):
        super().__init__()
        p = 1.5
        self.k = [p ** 4, 4 * p ** 3, 6 * p * p, 4 * p]
        self.c = [9.0, 6.0]
        self.scenario = scenario

    def evaluate(self, t, m, r, x):
        self.calls += 1
        lin = helictl.linearize(m, r, self.scenario)
        k, c = self.k, self.c
        u1 = -(k[0] * lin["x1"] + k[1] * lin["x2"] + k[2] * lin["x3"] + k[3] * lin["x4"])
        u = np.append(u1, -(c[0] * lin["x5"] + c[1] * lin["x6"]))
        return np.linalg.solve(lin["G"], u - lin["F"]).tolist(), []


def python_controllers() -> None:
    s = helictl.Scenario.paper().set("simulation.horizon_s", 5.0)
    blf = timed(lambda: helictl.run(s, controllers={"blf": "blf"}))
    for name, c in [("no-op", Nothing()), ("feedback linearization", Linearizing(s))]:
        t = timed(lambda: helictl.run(s, controllers={name: c}))
        print(f"a Python controller ({name}): {t / c.calls * 1e6:.1f} us per evaluation, "
              f"{c.calls} evaluations in {t:.2f} s (the BLF in Rust: {blf:.3f} s for the same 5 s)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cli", type=Path, default=REPO / "target" / "release" / "helictl")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--runs", type=int, default=1000)
    a = p.parse_args()
    single_run(a.cli, a.repeat)
    montecarlo(a.cli, a.runs)
    python_controllers()


if __name__ == "__main__":
    main()
