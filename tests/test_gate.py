import json

import pytest

from mctd.checkpoints import has_checkpoint
from mctd.errors import ConfigError
from mctd.eval import quality_report
from mctd.sections.gate import GATE_CHECKPOINTS, GATE_TARGETS, gate_section
from mctd.eval.quality_report import run_quality


def test_gate_checkpoints_are_committed_for_every_gated_maze():
    assert set(GATE_CHECKPOINTS) == set(GATE_TARGETS) == {"medium", "large", "giant"}
    assert all(has_checkpoint(preset, f"pointmaze-{maze}") for maze, preset in GATE_CHECKPOINTS.items())


def test_gate_verdict_pools_the_seeds_against_the_target(small_ckpt, tmp_path):
    out, cache = tmp_path / "out", tmp_path / "cache"
    rows, verdicts = gate_section({"medium": "small"}, 4, out, checkpoints_root=small_ckpt.parent.parent,
                                  seeds=(0, 1), cache=cache)
    (v,) = verdicts
    valid = next(r for r in rows if r["metric"] == "valid")
    assert v["valid"] == valid["mean"] and valid["n"] == 8 and "DDIM eta 1" in valid["setting"]
    assert "sampling seeds 0-1" in valid["setting"] and v["seeds"] == [0, 1]
    per_seed = next(r for r in rows if r["metric"] == "valid_per_seed")
    assert per_seed["n"] == 2 and per_seed["mean"] == pytest.approx(v["valid"]) == sum(v["valid_per_seed"]) / 2
    alone = run_quality(small_ckpt.parent.parent / "small" / "pointmaze-medium", 4, seed=1, eta=1.0)
    assert v["valid_per_seed"][1] == alone["valid"]  # each seed's reading is that seed's own measurement
    assert v["target"] == 0.9 and v["met"] == (v["valid"] >= 0.9) and v["preset"] == "small"
    assert 0 <= v["shallow_touch"] <= 1 - v["wall_free"]
    shallow = next(r for r in rows if r["metric"] == "shallow_touch")
    assert shallow["mean"] == v["shallow_touch"] and shallow["n"] == 8
    assert (out / "gate.md").exists() and (out / "gate_samples_medium.png").exists()
    prov = json.loads((out / "gate_provenance.json").read_text())
    assert prov["verdicts"] == verdicts and prov["parameters"]["seeds"] == [0, 1]
    assert prov["measured_seconds"] == pytest.approx(sum(s["seconds"] for s in prov["summaries"]), abs=0.1)
    assert len(list(cache.glob("*.json"))) == len(list(cache.glob("*.npz"))) == 2


def test_gate_resumes_from_its_cache(small_ckpt, tmp_path, monkeypatch):
    kwargs = dict(checkpoints_root=small_ckpt.parent.parent, seeds=(0, 1), cache=tmp_path / "cache")
    first = gate_section({"medium": "small"}, 4, tmp_path / "a", **kwargs)

    def no_sampling(*args, **kw):
        raise AssertionError("a cached seed was measured again")

    monkeypatch.setattr(quality_report, "run_quality", no_sampling)
    assert gate_section({"medium": "small"}, 4, tmp_path / "b", **kwargs) == first
    with pytest.raises(AssertionError, match="measured again"):  # a new seed is measured, not guessed
        gate_section({"medium": "small"}, 4, tmp_path / "c", **dict(kwargs, seeds=(0, 2)))
    monkeypatch.setattr(quality_report, "code_digest", lambda: "changed")
    with pytest.raises(AssertionError, match="measured again"):  # other measuring code: not reused
        gate_section({"medium": "small"}, 4, tmp_path / "d", **kwargs)


def test_gate_rejects_repeated_or_missing_seeds(tmp_path):
    for seeds in ((), (0, 0)):
        with pytest.raises(ConfigError, match="distinct"):
            gate_section({"medium": "small"}, 4, tmp_path, seeds=seeds)


def test_gate_rejects_a_maze_without_a_target(tmp_path):
    with pytest.raises(ConfigError, match="'tiny'.*medium"):
        gate_section({"tiny": "small"}, 4, tmp_path)
