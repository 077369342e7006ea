import json

import pytest

from mctd.checkpoints import get_checkpoint, train_checkpoint
from mctd.config import load_preset
from mctd.errors import ConfigError


def step_of(directory):
    return json.loads((directory / "config.json").read_text())["step"]


def test_get_checkpoint_resumes_a_stopped_run_instead_of_retraining_it(tmp_path, data_root):
    directory = tmp_path / "small" / "pointmaze-medium"
    train_checkpoint(load_preset("small"), "pointmaze-medium", directory, data_root, progress=False, max_steps=30)
    first = (directory / "train_log.jsonl").read_text().splitlines()
    # Without train_if_missing the stopped run is returned as it is.
    assert get_checkpoint("small", "pointmaze-medium", tmp_path) == directory and step_of(directory) == 30
    get_checkpoint("small", "pointmaze-medium", tmp_path, train_if_missing=True, dataset_root=data_root)
    log = (directory / "train_log.jsonl").read_text().splitlines()
    assert [json.loads(x)["step"] for x in log] == [10, 20, 30, 40, 50, 60] and step_of(directory) == 60
    assert log[:3] == first  # the first 30 steps (their timings included) kept, not trained again


def test_get_checkpoint_keeps_an_unfinished_run_without_its_resume_state(tmp_path, data_root):
    directory = tmp_path / "small" / "pointmaze-medium"
    train_checkpoint(load_preset("small"), "pointmaze-medium", directory, data_root, progress=False, max_steps=30)
    (directory / "train_state.pt").unlink()
    get_checkpoint("small", "pointmaze-medium", tmp_path, train_if_missing=True, dataset_root=data_root)
    assert step_of(directory) == 30 and (directory / "model.safetensors").exists()


def test_convert_weights_to_float16_halves_the_file_and_loads_into_the_float32_model(tmp_path, small_ckpt):
    import shutil

    import pytest
    import torch

    from mctd.diffusion.checkpoint import convert_weights
    from mctd.diffusion.model import PlanDenoiser
    from mctd.errors import ConfigError

    directory = tmp_path / "ckpt"
    shutil.copytree(small_ckpt, directory)
    before = (directory / "model.safetensors").stat().st_size
    full = PlanDenoiser.load(directory)
    size = convert_weights(directory, "float16")
    half = PlanDenoiser.load(directory)
    assert before * 0.45 < size < before * 0.55
    assert json.loads((directory / "config.json").read_text())["weights_dtype"] == "float16"
    for (name, a), (_, b) in zip(full.net.state_dict().items(), half.net.state_dict().items()):
        assert b.dtype == torch.float32, name
        assert torch.allclose(a, b, rtol=1e-3, atol=1e-4), name   # float16 keeps ~3 significant digits
    with pytest.raises(ConfigError, match=r"unknown weights dtype 'int8'; choose one of \['float16', 'float32'\]"):
        convert_weights(directory, "int8")


def test_a_committed_checkpoint_of_another_recipe_is_never_deleted(tmp_path, data_root, monkeypatch):
    import mctd.checkpoints
    import pytest

    from mctd.errors import ConfigError

    committed, runs = tmp_path / "committed", tmp_path / "runs"
    monkeypatch.setattr(mctd.checkpoints, "CHECKPOINTS_DIR", committed)
    for root in (committed, runs):  # trained with an older recipe of `small` (another lr)
        train_checkpoint(load_preset("small", {"train.lr": 2e-3}), "pointmaze-medium", root / "small" / "pointmaze-medium",
                         data_root, progress=False, max_steps=10)
    directory = committed / "small" / "pointmaze-medium"
    files = sorted(p.name for p in directory.iterdir())
    assert get_checkpoint("small", "pointmaze-medium") == directory  # used as it is
    with pytest.raises(ConfigError, match=r"committed checkpoint .* another 'small' recipe \(train.lr\); it is never "
                                          r"retrained in place"):
        get_checkpoint("small", "pointmaze-medium", train_if_missing=True, dataset_root=data_root)
    assert sorted(p.name for p in directory.iterdir()) == files and step_of(directory) == 10
    local = get_checkpoint("small", "pointmaze-medium", runs, train_if_missing=True, dataset_root=data_root)
    assert step_of(local) == 60 and json.loads((local / "config.json").read_text())["train"]["lr"] == 1e-3  # retrained


def test_checkpoints_follow_a_presets_task_mapping(tmp_path, small_ckpt, monkeypatch, capsys):
    import shutil

    import mctd.config
    from mctd.checkpoints import has_checkpoint, split_available
    from mctd.eval.store import EpisodeStore
    from mctd.eval.cells import load_model_and_task
    from mctd.eval.sweep import missing_models, run_sweep
    from mctd.planners.registry import model_preset

    (tmp_path / "presets").mkdir()
    for name in ("small", "diffuser_small", "cube_small", "diffuser_cube_small"):  # small's tasks: name the cube ones
        shutil.copy(mctd.config.preset_path(name), tmp_path / "presets")
    (tmp_path / "presets" / "mapped.yaml").write_text("base: small\ntasks: {pointmaze-medium: small}\n")
    shutil.copytree(mctd.config.PARAMS_DIR / "performers", tmp_path / "performers")
    monkeypatch.setattr(mctd.config, "PARAMS_DIR", tmp_path)
    root = small_ckpt.parent.parent                          # holds small/pointmaze-medium only
    assert get_checkpoint("mapped", "pointmaze-medium", root) == small_ckpt
    assert has_checkpoint("mapped", "pointmaze-medium", root) and not has_checkpoint("mapped", "pointmaze-large", root)
    assert split_available("mapped", ["medium", "large"], root) == (["pointmaze-medium"], ["pointmaze-large"])
    assert "no 'mapped' checkpoint for pointmaze-large: skipped" in capsys.readouterr().out
    assert load_model_and_task("mapped", "pointmaze-medium", root)[0].config["preset"] == "small"
    # Diffuser plans with the twin of the named preset's lineage, not with the mapped preset's.
    assert (model_preset("mctd", "mapped", "pointmaze-medium"), model_preset("mctd", "mapped")) == ("small", "mapped")
    assert model_preset("diffuser", "mapped", "pointmaze-medium") == "diffuser_small"
    assert missing_models("mapped", ["pointmaze-medium"], ["mctd", "diffuser"], root) == ["diffuser_small/pointmaze-medium"]
    (record,) = run_sweep(EpisodeStore(tmp_path / "episodes.jsonl"), "mapped", ["pointmaze-medium"], ["mctd"], [1], [0],
                          {"mctd": {"max_search": 3}}, root, progress=False)
    assert record["params"]["preset"] == "small"             # provenance names the model that planned


def test_a_recipes_stop_at_ends_that_tasks_run_and_counts_as_finished(tmp_path, data_root):
    preset = load_preset("small", {"train.stop_at": "{pointmaze-medium: 20, pointmaze-large: 40}"})
    assert preset.train.last_step("pointmaze-medium") == 20 and preset.train.last_step("pointmaze-giant") == 60
    directory = tmp_path / "small" / "pointmaze-medium"
    train_checkpoint(preset, "pointmaze-medium", directory, data_root, progress=False)
    assert step_of(directory) == 20
    with pytest.raises(ConfigError, match=r"train.stop_at.pointmaze-medium must be a step in 1..steps \(60\), got 61"):
        load_preset("small", {"train.stop_at": "{pointmaze-medium: 61}"})
    with pytest.raises(ConfigError, match="is not a mapping"):
        load_preset("small", {"train.stop_at": "20"})
