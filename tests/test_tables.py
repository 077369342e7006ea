import csv
import json

import pytest

from mctd.errors import ConfigError
from mctd.eval.paper_numbers import paper_rows
from mctd.eval.provenance import write_provenance
from mctd.eval.tables import COLUMNS, row, write_table
from mctd.notebook import output_dir, parameters


def test_tidy_table_round_trip(tmp_path):
    rows = [row("pointmaze-medium", "MCTD", "cpu", "success", [1.0, 0.8]),
            *paper_rows("table1_pointmaze", ["pointmaze-medium"], ["MCTD"])]
    path = write_table(rows, tmp_path, "t", percent=("success",))
    with open(path) as f:
        back = list(csv.DictReader(f))
    assert tuple(back[0]) == COLUMNS
    assert float(back[0]["mean"]) == pytest.approx(0.9) and float(back[0]["std"]) == pytest.approx(0.1)
    assert back[1]["source"] == "paper" and float(back[1]["mean"]) == 1.0
    md = (tmp_path / "t.md").read_text()
    assert "| pointmaze-medium | MCTD | cpu | success | 90.0 ± 10.0% | 2 | ours |" in md


def test_provenance_records_revision_parameters_and_machine(tmp_path):
    write_provenance(tmp_path / "p.json", dict(seeds=[0, 1]), 12.34)
    p = json.loads((tmp_path / "p.json").read_text())
    assert p["parameters"] == {"seeds": [0, 1]} and p["wall_seconds"] == 12.3
    assert p["machine"]["cores"] >= 1 and len(p["git_revision"]) >= 7


def test_notebook_parameters_parse_papermill_strings():
    p = parameters(dict(small="false", seeds="[0, 1]", samples="5"), dict(small=bool, seeds=list[int], samples=int))
    assert p == dict(small=False, seeds=[0, 1], samples=5)
    with pytest.raises(ConfigError, match="unknown notebook parameter 'smal'"):
        parameters(dict(smal="true"), dict(small=bool))


def test_small_mode_writes_outside_tracked_figures():
    assert "runs/small" in str(output_dir("01_maze", small=True))
    assert str(output_dir("01_maze", small=False)).endswith("figures/01_maze")
