import json

from mctd.checkpoints import get_checkpoint
from mctd.config import load_preset
from mctd.diffusion.training import train


def step_of(directory):
    return json.loads((directory / "config.json").read_text())["step"]


def test_get_checkpoint_resumes_a_stopped_run_instead_of_retraining_it(tmp_path, data_root):
    directory = tmp_path / "small" / "pointmaze-medium"
    train(load_preset("small"), "pointmaze-medium", directory, data_root, progress=False, max_steps=30)
    first = (directory / "train_log.jsonl").read_text().splitlines()
    # Without train_if_missing the stopped run is returned as it is.
    assert get_checkpoint("small", "pointmaze-medium", tmp_path) == directory and step_of(directory) == 30
    get_checkpoint("small", "pointmaze-medium", tmp_path, train_if_missing=True, dataset_root=data_root)
    log = (directory / "train_log.jsonl").read_text().splitlines()
    assert [json.loads(x)["step"] for x in log] == [10, 20, 30, 40, 50, 60] and step_of(directory) == 60
    assert log[:3] == first  # the first 30 steps (their timings included) kept, not trained again


def test_get_checkpoint_keeps_an_unfinished_run_without_its_resume_state(tmp_path, data_root):
    directory = tmp_path / "small" / "pointmaze-medium"
    train(load_preset("small"), "pointmaze-medium", directory, data_root, progress=False, max_steps=30)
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
