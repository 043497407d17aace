"""helictl.montecarlo and merge: the command line's studies, the same rows and bytes."""

import json
import os
import signal
import subprocess
import threading
import time

import pandas as pd
import pytest

import helictl

RUNS = 10


@pytest.fixture(scope="module")
def scenario():
    return helictl.Scenario.load(helictl.bundled_scenario("montecarlo-paper")).set(
        "simulation.horizon_s", 3.0
    )


def test_rows_are_the_command_lines(scenario, helictl_bin, tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(scenario.to_toml())
    out = tmp_path / "cli"
    subprocess.run(
        [str(helictl_bin), "montecarlo", str(path), "--runs", str(RUNS), "--seed", "7",
         "--out", str(out)],
        check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    rows = helictl.montecarlo(scenario, RUNS, seed=7)
    cli = pd.read_csv(out / "runs.csv", **helictl.READ_CSV_EXACT)
    pd.testing.assert_frame_equal(rows, cli)
    assert len(rows) == 2 * RUNS
    assert set(rows["controller"]) == {"blf", "backstepping"}
    assert "sampled:initial.position_m[0]" in rows.columns


def test_the_same_rows_on_any_thread_count_and_with_overrides(scenario):
    one = helictl.montecarlo(scenario, RUNS, seed=3, threads=1, controllers="blf")
    two = helictl.montecarlo(scenario, RUNS, seed=3, threads=2, controllers=["blf"])
    pd.testing.assert_frame_equal(one, two)
    assert set(one["controller"]) == {"blf"}
    longer = helictl.montecarlo(scenario, 2, seed=3, controllers="blf",
                                overrides={"simulation.horizon_s": 4.0})
    assert (longer["simulated_until_s"] == 4.0).all()
    assert scenario.to_toml(resolved=True).count("horizon_s = 3.0") == 1


def test_shards_merge_into_the_bytes_of_one_job(scenario, tmp_path):
    whole = tmp_path / "whole"
    helictl.montecarlo(scenario, RUNS, seed=5, out=whole)
    shards = [tmp_path / f"shard-{k}" for k in (1, 2, 3)]
    for k, d in enumerate(shards, start=1):
        helictl.montecarlo(scenario, RUNS, seed=5, shard=(k, 3), out=d)
    merged = tmp_path / "merged"
    rows = helictl.merge(shards, merged)
    assert len(rows) == 2 * RUNS
    for name in ["runs.csv", "summary.json"]:
        assert (merged / name).read_bytes() == (whole / name).read_bytes(), name


def test_bad_arguments_are_refused(scenario):
    with pytest.raises(RuntimeError, match="--runs must be"):
        helictl.montecarlo(scenario, 0)
    with pytest.raises(RuntimeError, match="shard"):
        helictl.montecarlo(scenario, 4, shard=(3, 2))
    with pytest.raises(RuntimeError, match="controllers"):
        helictl.montecarlo(scenario, 4, controllers="pid")


def interrupt_in(seconds):
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_a_study_and_commits_the_complete_runs(scenario, tmp_path):
    out = tmp_path / "partial"
    interrupt_in(1.0)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt, match="--resume"):
        helictl.montecarlo(scenario, 200_000, out=out, allow_large=True)
    assert time.monotonic() - started < 60
    study = json.loads((out / "summary.json").read_text())["study"]
    assert not study["complete"]
    assert 0 < study["completed_runs"] < 200_000
    rows = pd.read_csv(out / "runs.csv", **helictl.READ_CSV_EXACT)
    assert len(rows) == 2 * study["completed_runs"]


def test_ctrl_c_stops_a_run():
    long = helictl.Scenario.paper().set("simulation.horizon_s", 3600.0)
    interrupt_in(0.5)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        helictl.run(long, allow_large=True)
    assert time.monotonic() - started < 30


class Hover:
    """Holds the thrust and applies no torque; raises on request, to test the stop."""

    def __init__(self, fail=False):
        self.fail = fail

    def initial_state(self):
        return []

    def evaluate(self, t, measurement, reference, state):
        if self.fail and t > 0.2:
            raise ArithmeticError("diverged")
        return [0.0, 0.0, 0.0, 0.0], []


def test_python_controllers_fly_the_same_draws_beside_the_blf(scenario):
    both = helictl.montecarlo(scenario, 4, seed=2, controllers={"blf": "blf", "hover": Hover()})
    assert list(both["controller"]) == ["blf", "hover"] * 4
    assert list(both["run"]) == [0, 0, 1, 1, 2, 2, 3, 3]
    sampled = [c for c in both.columns if c.startswith("sampled:")]
    blf, hover = both[both.controller == "blf"], both[both.controller == "hover"]
    assert (blf[sampled + ["seed"]].to_numpy() == hover[sampled + ["seed"]].to_numpy()).all()
    alone = helictl.montecarlo(scenario, 4, seed=2, controllers="blf")
    pd.testing.assert_frame_equal(blf.reset_index(drop=True), alone)
    assert (hover["status"] == "completed").all()


def test_a_python_controller_that_raises_stops_its_runs_and_warns(scenario):
    with pytest.warns(RuntimeWarning, match="ArithmeticError: diverged"):
        rows = helictl.montecarlo(scenario, 3, controllers={"bad": Hover(fail=True)}, threads=2)
    assert (rows["status"] == "stopped").all()
    assert (rows["stop_kind"] == "controller").all()


def test_ctrl_c_stops_a_study_of_python_controllers(scenario):
    interrupt_in(1.0)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        helictl.montecarlo(scenario, 100_000, controllers={"hover": Hover()}, allow_large=True)
    assert time.monotonic() - started < 60


class Flaky(Hover):
    """Raises in initial_state() every other time it is asked, and in evaluate() later."""

    def __init__(self):
        super().__init__(fail=True)
        self.asked = 0

    def initial_state(self):
        self.asked += 1
        if self.asked % 2 == 0:
            raise LookupError("no state today")
        return []


def test_controllers_that_fail_in_both_ways_on_many_threads_finish(scenario):
    flaky = Flaky()
    # The check before the study asks first (the 1st call: it passes); then every other run fails.
    with pytest.warns(RuntimeWarning):
        rows = helictl.montecarlo(scenario, 24, controllers={"flaky": flaky}, threads=2)
    assert len(rows) == 24
    assert (rows["status"] == "stopped").all()


def test_a_study_flies_every_controller_of_the_scenario(scenario):
    s = scenario.copy()
    text = s.to_toml() + (
        "\n[[controllers]]\nname = \"blf\"\nkind = \"blf\"\n"
        "\n[[controllers]]\nname = \"unit\"\nkind = \"backstepping\"\nbarrier = \"unit\"\n"
    )
    s = helictl.Scenario.from_toml(text)
    rows = helictl.montecarlo(s, 4, seed=2)
    assert list(rows["controller"]) == ["blf", "unit"] * 4
    alone = helictl.montecarlo(s, 4, seed=2, controllers="unit")
    pd.testing.assert_frame_equal(
        alone, rows[rows["controller"] == "unit"].reset_index(drop=True)
    )


def test_a_study_whose_draws_exceed_the_run_limits_is_refused_before_any_work():
    text = helictl.Scenario.paper().to_toml() + (
        '\n[[montecarlo.vary]]\nkey = "simulation.horizon_s"\ndistribution = "uniform"\n'
        "low = 1.0\nhigh = 1e9\n"
    )
    started = time.monotonic()
    with pytest.raises(RuntimeError, match=r"montecarlo\.vary\[0\].*more than"):
        helictl.montecarlo(helictl.Scenario.from_toml(text), 4)
    assert time.monotonic() - started < 30


def test_a_normal_that_can_draw_an_invalid_scenario_warns():
    s = helictl.Scenario.from_toml(
        'name = "mass"\n[simulation]\nhorizon_s = 0.5\n'
        '[[montecarlo.vary]]\nkey = "plant.mass_kg"\ndistribution = "normal"\n'
        "mean = 8.0\nsd = 8.0\n"
    )
    with pytest.warns(UserWarning, match=r"draws below 0\.0000 make an invalid scenario; 16 %"):
        rows = helictl.montecarlo(s, runs=20, seed=1)
    assert (rows["status"] == "infeasible").any()
