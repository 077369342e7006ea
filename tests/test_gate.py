import json

import pytest

from mctd.checkpoints import has_checkpoint
from mctd.errors import ConfigError
from mctd.eval.gate import GATE_CHECKPOINTS, GATE_TARGETS, gate_section


def test_gate_checkpoints_are_committed_for_every_gated_maze():
    assert set(GATE_CHECKPOINTS) == set(GATE_TARGETS) == {"medium", "large", "giant"}
    assert all(has_checkpoint(preset, f"pointmaze-{maze}") for maze, preset in GATE_CHECKPOINTS.items())


def test_gate_verdict_is_the_valid_fraction_against_the_target(small_ckpt, tmp_path):
    rows, verdicts = gate_section({"medium": "small"}, 4, tmp_path, checkpoints_root=small_ckpt.parent.parent)
    (v,) = verdicts
    valid = next(r for r in rows if r["metric"] == "valid")
    assert v["valid"] == valid["mean"] and valid["n"] == 4 and "DDIM eta 1" in valid["setting"]
    assert v["target"] == 0.9 and v["met"] == (v["valid"] >= 0.9) and v["preset"] == "small"
    assert 0 <= v["shallow_touch"] <= 1 - v["wall_free"]
    shallow = next(r for r in rows if r["metric"] == "shallow_touch")
    assert shallow["mean"] == v["shallow_touch"] and shallow["n"] == 4
    assert (tmp_path / "gate.md").exists() and (tmp_path / "gate_samples_medium.png").exists()
    assert json.loads((tmp_path / "gate_provenance.json").read_text())["verdicts"] == verdicts


def test_gate_rejects_a_maze_without_a_target(tmp_path):
    with pytest.raises(ConfigError, match="'tiny'.*medium"):
        gate_section({"tiny": "small"}, 4, tmp_path)
