"""helictl.Scenario: loading, --set keys, errors that name key, line and rule, the check."""

import math

import pytest

import helictl
from conftest import REPO


def test_paper_scenario_checks_feasible():
    barriers = helictl.Scenario.paper().check()
    assert list(barriers)[:3] == ["e1[x]", "e1[y]", "e1[z]"]
    assert len(barriers) == 14
    e1x = barriers["e1[x]"]
    assert e1x["value"] == pytest.approx(-8.0) and e1x["bound"] == 10.0
    assert e1x["key"] == "controller.bounds.kb1_m[0]"
    assert all(b["usage"] < 1.0 for b in barriers.values())


def test_check_refuses_what_run_would_refuse_as_too_large():
    s = helictl.Scenario.paper().set("simulation.output_rate_hz", 1e9)
    with pytest.raises(RuntimeError, match="rows, more than") as checked:
        s.check()
    with pytest.raises(RuntimeError, match="rows, more than") as ran:
        helictl.run(s)
    assert str(checked.value) == str(ran.value)
    assert len(s.check(allow_large=True)) == 14


def test_every_scenario_of_the_repository_is_bundled():
    shipped = sorted(p.stem for p in (REPO / "scenarios").glob("*.toml"))
    assert helictl.bundled_scenarios() == shipped
    for name in shipped:
        s = helictl.Scenario.load(helictl.bundled_scenario(name))
        assert s.to_toml() == (REPO / "scenarios" / f"{name}.toml").read_text()
    with pytest.raises(KeyError, match="paper"):
        helictl.bundled_scenario("no-such-scenario")


def test_set_takes_the_command_lines_keys_and_chains():
    s = helictl.Scenario.paper()
    same = s.set("plant.mass_kg", 8.0).set("simulation.horizon_s", 5)
    assert same is s
    assert s.overrides == [("plant.mass_kg", "8.0"), ("simulation.horizon_s", "5")]
    resolved = s.to_toml(resolved=True)
    assert "mass_kg = 8.0" in resolved
    back = helictl.Scenario.from_toml(resolved)
    assert back.to_toml(resolved=True) == resolved


def test_a_refused_value_names_key_and_rule_and_changes_nothing():
    s = helictl.Scenario.paper().set("plant.mass_kg", 8.0)
    with pytest.raises(helictl.ScenarioError) as info:
        s.set("plant.mass_kg", -1.0)
    assert info.value.key == "plant.mass_kg"
    assert "must be > 0" in info.value.rule
    assert isinstance(info.value, ValueError)
    assert s.overrides == [("plant.mass_kg", "8.0")]


def test_a_bad_file_names_the_line():
    text = helictl.Scenario.paper().to_toml().replace("mass_kg = 8.0", "mass_kg = \"heavy\"", 1)
    assert text != helictl.Scenario.paper().to_toml()
    with pytest.raises(helictl.ScenarioError) as info:
        helictl.Scenario.from_toml(text)
    assert info.value.key == "plant.mass_kg"
    line = next(i + 1 for i, t in enumerate(text.splitlines()) if "heavy" in t)
    assert info.value.line == line


def test_unknown_keys_and_infeasible_barriers_are_refused():
    with pytest.raises(helictl.ScenarioError) as info:
        helictl.Scenario.paper().set("plant.mass_lb", 3.0)
    assert "mass_lb" in str(info.value)
    s = helictl.Scenario.paper().set("controller.bounds.kb1_m", [5.0, 10.0, 10.0])
    with pytest.raises(helictl.ScenarioError) as info:
        s.check()
    assert "e1" in str(info.value)
    with pytest.raises(helictl.ScenarioError):
        helictl.run(s)


def test_a_huge_key_is_quoted_by_its_start():
    key = "k" * 1_000_000
    with pytest.raises(helictl.ScenarioError) as info:
        helictl.Scenario.from_toml(f"[plant]\n{key} = 1.0\n")
    assert info.value.key == "plant." + key  # the key itself, whole, as data
    assert len(str(info.value)) < 2000 and "more characters]" in str(info.value)
    assert len(info.value.rule) < 2000


def test_values_of_every_toml_type_convert():
    s = helictl.Scenario.paper()
    s.set("simulation.integrator", "rk4")
    s.set("initial.position_m", (1.0, 2, 1.5))
    with pytest.raises(TypeError):
        s.set("plant.mass_kg", object())


def test_a_csv_reference_is_read_with_its_file_and_flies(tmp_path):
    rows = ["t_s,x_m,y_m,z_m,psi_rad"]
    for i in range(45):
        t = 0.1 * i
        rows.append(f"{t!r},{10 * math.cos(0.2 * t)!r},{10 * math.sin(0.2 * t)!r},"
                    f"{5 + 0.1 * t!r},{0.1 * math.sin(0.1 * t)!r}")
    (tmp_path / "flight.csv").write_text("\n".join(rows) + "\n")
    path = tmp_path / "tabulated.toml"
    path.write_text('[reference]\nkind = "csv"\npath = "flight.csv"\n'
                    '[simulation]\nhorizon_s = 4.0\n')
    s = helictl.Scenario.load(path)
    text = s.to_toml()
    assert 'kind = "table"' in text and 'source = "flight.csv"' in text
    tabulated = helictl.run(s)["blf"].timeseries
    paper = helictl.run(helictl.Scenario.paper().set("simulation.horizon_s", 4.0))["blf"].timeseries
    assert abs(tabulated["x_m"] - paper["x_m"]).max() < 1e-6
    (tmp_path / "flight.csv").write_text("\n".join(rows[:3] + [rows[2]]) + "\n")
    with pytest.raises(ValueError, match="line 4"):
        helictl.Scenario.load(path)
