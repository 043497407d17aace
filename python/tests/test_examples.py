"""The examples run as documented: the Dask study, the Slurm array, the paper's figures."""

import json
import os
import subprocess
import sys

import pytest

import helictl
from conftest import REPO

EXAMPLES = REPO / "examples"
RUNS = 12


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    s = helictl.Scenario.load(helictl.bundled_scenario("montecarlo-paper"))
    path = tmp_path_factory.mktemp("scenario") / "study.toml"
    path.write_text(s.set("simulation.horizon_s", 2.0).to_toml())
    return path


def same_study(a, b):
    for name in ["runs.csv", "summary.json", "scenario.toml"]:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    figures = sorted(p.name for p in (a / "figures").iterdir())
    assert figures == sorted(p.name for p in (b / "figures").iterdir())
    for f in figures:
        assert (a / "figures" / f).read_bytes() == (b / "figures" / f).read_bytes(), f


def test_a_dask_study_merges_into_the_bytes_of_one_job(study_file, tmp_path):
    pytest.importorskip("dask.distributed")
    sys.path.insert(0, str(EXAMPLES / "python"))
    try:
        import montecarlo_dask
    finally:
        sys.path.pop(0)
    whole = tmp_path / "whole"
    helictl.montecarlo(str(study_file), RUNS, seed=4, out=whole)
    merged = montecarlo_dask.fly(str(study_file), RUNS, shards=3, out=tmp_path / "dask", seed=4,
                                 workers=2)
    same_study(merged, whole)
    assert not (tmp_path / "dask.shards").exists()


def test_the_slurm_array_merges_into_the_bytes_of_one_job(study_file, helictl_bin, tmp_path):
    env = dict(os.environ, SCENARIO=str(study_file), RUNS=str(RUNS), SEED="4",
               OUT=str(tmp_path / "study"), HELICTL=str(helictl_bin), SLURM_ARRAY_TASK_COUNT="3")
    for k in (1, 2, 3):
        subprocess.run(["bash", str(EXAMPLES / "slurm" / "montecarlo.sbatch")], check=True,
                       env=dict(env, SLURM_ARRAY_TASK_ID=str(k)), stdout=subprocess.DEVNULL)
    shards = [str(tmp_path / "study.shards" / f"shard-{k}") for k in (1, 2, 3)]
    subprocess.run([str(helictl_bin), "merge", *shards, "--out", str(tmp_path / "study")],
                   check=True, stdout=subprocess.DEVNULL)
    whole = tmp_path / "whole"
    helictl.montecarlo(str(study_file), RUNS, seed=4, out=whole)
    same_study(tmp_path / "study", whole)


def test_paper_py_draws_its_figures(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "figures"
    done = subprocess.run([sys.executable, str(EXAMPLES / "python" / "paper.py"), "--out", str(out),
                           "--horizon", "3"], check=True, capture_output=True, text=True)
    for name in ["fig03_position_error.png", "barrier_usage.png"]:
        assert (out / name).stat().st_size > 10_000
    assert "[not-judged]" in done.stdout  # 3 s is shorter than the settling time


def test_the_notebook_uses_paper_py():
    nb = json.loads((EXAMPLES / "python" / "paper.ipynb").read_text())
    code = "".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    assert "from paper import" in code
    import ast
    for c in nb["cells"]:
        if c["cell_type"] == "code":
            ast.parse("".join(c["source"]).replace(";", ""))
