"""Bad notebook parameters stop a notebook in its setup cell, naming the value and what is allowed,
before anything is written (each notebook's parameter cell and the cell after it, run as papermill
would with one injected value)."""
import json
from pathlib import Path

import pytest

import mctd.notebook as notebook
from mctd.errors import ConfigError

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def setup_cells(name: str) -> tuple[str, str]:
    """(parameter cell, the code cell after it) of notebook `name`."""
    cells = [c for c in json.loads((NOTEBOOKS / f"{name}.ipynb").read_text())["cells"] if c["cell_type"] == "code"]
    k = next(i for i, c in enumerate(cells) if "parameters" in c["metadata"].get("tags", []))
    return "".join(cells[k]["source"]), "".join(cells[k + 1]["source"])


def run_setup(name: str, injected: dict, monkeypatch, tmp_path):
    """Run the setup of `name` with `injected` as papermill's injected cell; output under tmp_path."""
    monkeypatch.setattr(notebook, "RUNS", tmp_path / "runs")
    monkeypatch.setattr(notebook, "SMALL_OUT", tmp_path / "runs" / "small")
    monkeypatch.setattr(notebook, "injected_names", lambda history=None: list(injected))
    params, setup = setup_cells(name)
    ns = {}
    exec(params, ns)
    ns.update(injected)
    exec(setup, ns)
    return ns


BAD = [  # (notebook, parameter, value as papermill passes it, message)
    ("00_denoiser", "mazes", "['medium', 'tiny']", "unknown point maze in mazes: 'tiny'; valid choices: medium, large, giant"),
    ("00_denoiser", "samples", "0", "samples must be a count at least 1, got 0"),
    ("00_denoiser", "presets", "['cpu', 'gpu']", "unknown preset in presets: 'gpu'"),
    ("00_denoiser", "gate_eta", "-1", "gate_eta must be a number at least 0, got -1.0"),
    ("00_denoiser", "gate_seeds", "[-1]", "gate_seeds must be a whole number in 0..4294966, got -1"),
    ("01_maze", "mazes", "['huge']", "unknown point maze in mazes: 'huge'"),
    ("01_maze", "tables", "['table9']", "unknown maze table in tables: 'table9'; valid choices: table1_pointmaze"),
    ("01_maze", "task_ids", "[0, 1]", "task_ids must be a whole number in 1..5, got 0"),
    ("01_maze", "seeds", "[1.5]", "seeds[0] = 1.5 is not an integer"),
    ("01_maze", "max_search", "0", "max_search must be a count at least 1, got 0"),
    ("01_maze", "paper_diffuser_mazes", "['huge']", "unknown point maze in paper_diffuser_mazes: 'huge'"),
    ("01_maze", "stitch_mazes", "['giant-stitch']", "unknown stitch maze in stitch_mazes: 'giant-stitch'"),
    ("01_maze", "preset", "gpu", "unknown preset in preset: 'gpu'"),
    ("02_cubes", "cubes", "['quintuple']", "unknown cube count in cubes: 'quintuple'; valid choices: single, double"),
    ("02_cubes", "task_ids", "[6]", "task_ids must be a whole number in 1..5, got 6"),
    ("02_cubes", "performer_trials", "-3", "performer_trials must be a count at least 1, got -3"),
    ("04_scaling", "max_searches", "[10, 0]", "max_searches must be a count at least 1, got 0"),
    ("04_scaling", "diffuser_steps", "['ten']", "diffuser_steps[0] = 'ten' is not an integer"),
    ("04_scaling", "bench_mazes", "['tiny']", "unknown point maze in bench_mazes: 'tiny'"),
    ("04_scaling", "bench_seeds", "[-2]", "bench_seeds must be a whole number in 0..4294966, got -2"),
    ("05_ablations", "ablations", "['depth']", "unknown ablation in ablations: 'depth'; valid choices: greedy_search"),
    ("05_ablations", "subplan_mazes", "['tiny']", "unknown point maze in subplan_mazes: 'tiny'"),
    ("05_ablations", "max_search", "many", "max_search = 'many' is not an integer"),
    ("05_ablations", "seeds", "[4294967]", "seeds must be a whole number in 0..4294966, got 4294967"),
    ("05_ablations", "small", "maybe", "small = 'maybe'"),
    ("05_ablations", "mazes_typo", "['medium']", "unknown notebook parameter 'mazes_typo'"),
]


@pytest.mark.parametrize("name, parameter, value, message", BAD)
def test_a_bad_notebook_parameter_stops_the_setup_naming_it(name, parameter, value, message, monkeypatch, tmp_path):
    with pytest.raises(ConfigError) as err:
        run_setup(name, {parameter: value}, monkeypatch, tmp_path)
    assert message in str(err.value)
    assert not (tmp_path / "runs").exists()  # refused before anything is written


@pytest.mark.parametrize("name", ["00_denoiser", "01_maze", "02_cubes", "04_scaling", "05_ablations"])
def test_every_notebooks_defaults_pass_its_checks(name, monkeypatch, tmp_path):
    ns = run_setup(name, {"small": "true"}, monkeypatch, tmp_path)
    assert ns["p"]["small"] is True


def test_metric_table_pivots_each_metric_mean_and_names_an_empty_table():
    rows = [dict(task="pointmaze-large", method="mctd", metric="success", mean=0.5612),
            dict(task="pointmaze-large", method="mctd", metric="searches", mean=41.0),
            dict(task="pointmaze-giant", method="mctd", metric="success", mean=0.42)]
    table = notebook.metric_table(rows, ["task", "method"], "nothing yet")
    assert list(table.columns) == ["searches", "success"]
    assert table.loc[("pointmaze-large", "mctd"), "success"] == 0.56
    assert table.loc[("pointmaze-large", "mctd"), "searches"] == 41.0
    assert table.loc[("pointmaze-giant", "mctd"), "searches"] != table.loc[("pointmaze-giant", "mctd"), "searches"]  # NaN
    assert notebook.metric_table([], "task", "nothing yet") == "nothing yet"
