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
