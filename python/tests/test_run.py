"""helictl.run: the command line's runs, bit for bit, and controllers written in Python."""

import json
import math
import subprocess

import numpy as np
import pandas as pd
import pytest

import helictl


def short(scenario, horizon_s=4.0):
    return scenario.set("simulation.horizon_s", horizon_s)


@pytest.fixture(scope="module")
def paper_runs():
    return helictl.run(helictl.Scenario.paper())


def test_runs_are_the_command_lines_bit_for_bit(paper_runs, helictl_bin, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([str(helictl_bin), "run", "--out", str(out), "--no-plots"], check=True,
                   stdout=subprocess.DEVNULL)
    files = json.loads((out / "metrics.json").read_text())
    assert list(paper_runs) == ["blf", "backstepping"]
    for entry in files["controllers"]:
        run = paper_runs[entry["controller"]]
        assert run.metrics == entry
        csv = pd.read_csv(out / entry["controller"] / "timeseries.csv", **helictl.READ_CSV_EXACT)
        assert list(run.timeseries.columns) == list(csv.columns)
        assert run.timeseries.shape == csv.shape
        for c in csv.columns:
            a, b = run.timeseries[c].to_numpy(), csv[c].to_numpy()
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), c
    assert paper_runs.verdicts == files["verdicts"]
    assert paper_runs.warnings == files["warnings"]
    assert paper_runs.position_differences == files["position_differences"]


def test_a_run_has_status_columns_and_float_arrays(paper_runs):
    blf = paper_runs["blf"]
    assert blf.status == "completed" and blf.stop is None
    assert list(blf.timeseries.columns) == helictl._helictl.timeseries_columns()
    assert blf.timeseries["t_s"].iloc[-1] == 60.0
    assert all(t == np.float64 for t in blf.timeseries.dtypes)
    assert blf.metrics["max_usage"] < 1.0


class PolePlacement:
    """Feedback linearization with linear feedback, poles at -p: the Rust example's law."""

    def __init__(self, p=1.5, params=None):
        self.k = [p ** 4, 4 * p ** 3, 6 * p * p, 4 * p]
        q = 2 * p
        self.c = [q * q, 2 * q]
        self.params = params
        self.calls = 0

    def initial_state(self):
        return []

    def evaluate(self, t, measurement, reference, state):
        self.calls += 1
        lin = helictl.linearize(measurement, reference, self.params)
        k, c = self.k, self.c
        u1 = -(k[0] * lin["x1"] + k[1] * lin["x2"] + k[2] * lin["x3"] + k[3] * lin["x4"])
        u2 = -(c[0] * lin["x5"] + c[1] * lin["x6"])
        u = np.append(u1, u2)
        command = np.linalg.solve(lin["G"], u - lin["F"])
        return command.tolist(), []


def test_a_python_controller_flies_beside_the_blf():
    s = short(helictl.Scenario.paper(), 10.0)
    mine = PolePlacement(params=s)
    runs = helictl.run(s, controllers={"blf": "blf", "mine": mine})
    assert list(runs) == ["blf", "mine"]
    run = runs["mine"]
    assert run.status == "completed", run.stop
    assert mine.calls > 100
    assert run.metrics["controller"] == "mine"
    # The same barrier-usage columns against the scenario's bounds; e1 = x1 for it.
    ts = run.timeseries
    assert np.allclose(ts["e1x_m"], ts["x1x_m"])
    assert np.allclose(ts["x1x_m"], ts["x_m"] - ts["xd_m"])
    assert ts["usage_e1x"].iloc[0] == pytest.approx(0.8)
    # It tracks: the error shrinks from 8 m.
    assert abs(ts["e1x_m"].iloc[-1]) < 2.0
    # The built-in beside it is the same run as in the pair.
    pair = helictl.run(s)
    assert pair["blf"].metrics == runs["blf"].metrics


class Raises:
    def __init__(self, at_s, error):
        self.at_s, self.error = at_s, error

    def initial_state(self):
        return [0.0, 1.0]

    def evaluate(self, t, measurement, reference, state):
        if t >= self.at_s:
            raise self.error
        return [0.0, 0.0, 0.0, 0.0], [0.0, 0.0]


def test_an_exception_stops_the_run_with_it_as_the_cause():
    s = short(helictl.Scenario.paper(), 2.0)
    runs = helictl.run(s, controllers={"bad": Raises(0.5, ZeroDivisionError("boom"))})
    run = runs["bad"]
    assert any(w.startswith("the bad run STOPPED at t = ") for w in runs.warnings), runs.warnings
    assert run.status == "stopped"
    assert isinstance(run.stop["exception"], ZeroDivisionError)
    assert run.stop["kind"] == "controller"
    assert "ZeroDivisionError: boom" in run.stop["reason"]
    assert 0.4 < run.stop["time_s"] <= 0.5
    assert run.timeseries["t_s"].iloc[-1] <= run.stop["time_s"]
    assert run.metrics["status"] == "stopped"


def test_a_malformed_return_stops_the_run_and_says_what_was_wrong():
    class Short:
        def initial_state(self):
            return []

        def evaluate(self, t, m, r, x):
            return [1.0, 2.0], []

    run = helictl.run(short(helictl.Scenario.paper(), 1.0), controllers={"short": Short()})["short"]
    assert run.status == "stopped"
    assert isinstance(run.stop["exception"], ValueError)
    assert "4: T_M2, tau_x, tau_y, tau_z" in str(run.stop["exception"])


def test_keyboard_interrupt_in_a_controller_reaches_the_caller():
    with pytest.raises(KeyboardInterrupt):
        helictl.run(short(helictl.Scenario.paper(), 1.0),
                    controllers={"k": Raises(0.1, KeyboardInterrupt())})


def test_a_controller_is_checked_before_the_run():
    class NoEvaluate:
        def initial_state(self):
            return []

    with pytest.raises(TypeError, match="evaluate"):
        helictl.run(helictl.Scenario.paper(), controllers={"x": NoEvaluate()})

    class TooMany(Raises):
        def initial_state(self):
            return [0.0] * (65536 + 1)

    with pytest.raises(ValueError, match="at most 65536"):
        helictl.run(helictl.Scenario.paper(), controllers={"x": TooMany(1.0, None)})

    with pytest.raises(ValueError, match="built-in"):
        helictl.run(helictl.Scenario.paper(), controllers={"x": "pid"})


def test_the_state_is_integrated_with_the_derivative_returned():
    class Clock:
        """One state with derivative 1: it must read t back at every call."""

        def __init__(self):
            self.worst = 0.0

        def initial_state(self):
            return [0.0]

        def evaluate(self, t, m, r, state):
            self.worst = max(self.worst, abs(state[0] - t))
            # Hover thrust, no torque: the helicopter rises or falls a little; that is fine.
            return [0.0, 0.0, 0.0, 0.0], [1.0]

    clock = Clock()
    helictl.run(short(helictl.Scenario.paper(), 1.0), controllers={"clock": clock})
    assert clock.worst < 1e-9


def test_a_controller_may_have_many_states():
    class Clocks:
        """40 states with derivatives 1, 2, ..., 40: state i must read (i + 1) t at every call."""

        def __init__(self):
            self.worst, self.calls = 0.0, 0

        def initial_state(self):
            return [0.0] * 40

        def evaluate(self, t, m, r, state):
            self.calls += 1
            self.worst = max(self.worst, max(abs(x - (i + 1) * t) for i, x in enumerate(state)))
            return [0.0, 0.0, 0.0, 0.0], [float(i + 1) for i in range(40)]

    clocks = Clocks()
    run = helictl.run(short(helictl.Scenario.paper(), 0.5), controllers={"clocks": clocks})["clocks"]
    assert run.status == "completed"
    assert clocks.calls > 100 and clocks.worst < 1e-9

    class Counter:
        """A discrete-time controller of 30 states: each update adds k + 1 to state k."""
        commands = "extended"

        def initial_state(self):
            return [0.0] * 30

        def update(self, t, m, r, state, period_s):
            self.last = list(state)
            return [x + k + 1 for k, x in enumerate(state)], [0.0, 0.0, 0.0, 0.0]

    sampled = short(helictl.Scenario.paper(), 0.5).set("simulation.integrator", "rk4")
    sampled = sampled.set("simulation.controller_rate_hz", 100.0)
    counter = Counter()
    run = helictl.run(sampled, controllers={"counter": counter})["counter"]
    assert run.status == "completed"
    # The last update (at t = 0.5 s, the 51st) read the states of 50 updates.
    assert counter.last == [50.0 * (k + 1) for k in range(30)]


def test_linearize_gives_eq5_at_a_known_state():
    s = helictl.Scenario.paper()
    runs = helictl.run(short(s, 1.0), controllers={"blf": "blf"})
    row = runs["blf"].timeseries.iloc[50]
    m = {k: row[k] for k in helictl.measurement_names()}
    r = {k: 0.0 for k in helictl.reference_names()}
    for k in ["xd_m", "yd_m", "zd_m", "psid_rad"]:
        r[k] = row[k]
    lin = helictl.linearize(m, r, s)
    assert np.allclose(lin["x1"], [row["x_m"] - row["xd_m"], row["y_m"] - row["yd_m"], row["z_m"] - row["zd_m"]])
    assert lin["x5"] == pytest.approx(row["psi_rad"] - row["psid_rad"])
    assert lin["G"].shape == (4, 4) and lin["F"].shape == (4,)
    assert lin["G"][3, 0] == 0.0
    del m["T_M_N"]
    with pytest.raises(KeyError, match="T_M_N"):
        helictl.linearize(m, r)


def test_a_scenarios_controllers_fly_by_their_names():
    s = helictl.Scenario.load(helictl.bundled_scenario("controllers"))
    names = [c["name"] for c in s.controllers]
    assert names == ["blf", "blf-as-printed", "backstepping", "backstepping-unit", "linear"]
    assert [c["kind"] for c in s.controllers] == [
        "blf", "blf", "backstepping", "backstepping", "linear"
    ]
    runs = helictl.run(short(s, 2.0))
    assert list(runs) == names
    # The first BLF alone (accuracy, constraints), then two claims against each other one.
    assert len(runs.verdicts) == 2 + 2 * 4
    assert [v["against"] for v in runs.verdicts[2:]] == [n for n in names[1:] for _ in (0, 1)]
    assert [(d["of"], d["minus"]) for d in runs.position_differences] == [
        ("blf", n) for n in names[1:]
    ]
    # A controller of the scenario flies by name beside the built-in kinds.
    picked = helictl.run(short(s, 2.0), {"typo": "blf-as-printed", "paper": "blf"})
    assert picked["typo"].metrics["rmse_e1_m"] == runs["blf-as-printed"].metrics["rmse_e1_m"]
    with pytest.raises(ValueError, match="blf-as-printed"):
        helictl.run(short(s, 2.0), {"x": "lqr"})


class Counting:
    """A discrete-time, actuator-level controller: counts its updates and holds the hover
    thrust with T_T = 1e-3 × the count (a tiny moment), a = b = 0."""

    commands = "rotor"

    def __init__(self, thrust_n):
        self.thrust_n = thrust_n
        self.periods = set()

    def initial_state(self):
        return [0.0, -1.0]

    def update(self, t, m, r, state, period_s):
        self.periods.add(round(period_s, 12))
        count = state[0] + 1.0
        return [count, t], [self.thrust_n, 1e-3 * count, 0.0, 0.0]


def test_a_discrete_python_controller_updates_at_each_sample_and_commands_the_rotor():
    s = helictl.Scenario.load(helictl.bundled_scenario("four-controllers"))
    assert [c["kind"] for c in s.controllers] == ["blf", "backstepping", "linear", "cascade-pid"]
    s = short(s, 1.0).set("simulation.output_rate_hz", 1000.0)
    counting = Counting(78.48)
    runs = helictl.run(s, controllers={"counting": counting, "pid": "cascade-pid"})
    assert runs["counting"].status == "completed", runs["counting"].stop
    assert counting.periods == {0.01}
    ts = runs["counting"].timeseries
    # 100 Hz: the k-th sample's command (count k + 1) is held for the ten rows from it.
    expected = 1e-3 * (np.arange(len(ts)) // 10 + 1)
    assert len(ts) == 1001
    assert np.array_equal(ts["T_T_N"].to_numpy(), expected)
    assert runs["pid"].status == "completed"
    assert runs["pid"].metrics["max_usage"] < 1.0


def test_a_discrete_python_controller_is_checked_and_needs_controller_samples():
    class Wrong(Counting):
        commands = "torque"

    with pytest.raises(ValueError, match="rotor"):
        helictl.run(short(helictl.Scenario.paper(), 1.0), controllers={"w": Wrong(78.48)})
    # The paper flies Dop853 (continuous time): the run stops at t = 0 and says why.
    runs = helictl.run(short(helictl.Scenario.paper(), 1.0), controllers={"c": Counting(78.48)})
    assert runs["c"].status == "stopped"
    assert "discrete-time" in runs["c"].stop["reason"]
