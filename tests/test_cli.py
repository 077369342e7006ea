import subprocess
import sys

import pytest


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "mctd", *args], capture_output=True, text=True, timeout=120, cwd=cwd)


@pytest.mark.parametrize("args,message", [
    (("train", "--preset", "gpu", "--task", "pointmaze-medium", "--out", "x"), "unknown preset 'gpu'"),
    (("train", "--preset", "small", "--task", "pointmaze-tiny", "--out", "x"), "unknown task 'pointmaze-tiny'"),
    (("train", "--preset", "small", "--task", "pointmaze-medium", "--out", "x", "--set", "train.steps=ten"),
     "train.steps = 'ten' is not an integer"),
    (("train", "--preset", "small", "--task", "pointmaze-medium", "--out", "x", "--set", "steps"),
     "--set expects section.key=value"),
    (("generate", "tiny"), "unknown maze 'tiny'"),
    (("quality", "no/such/dir"), "no checkpoint at no/such/dir"),
    (("gate", "--mazes", "medium", "tiny", "--out", "x"), "unknown gate maze 'tiny'; valid choices: medium, large, giant"),
])
def test_bad_input_exits_2_with_a_message_naming_the_problem(args, message, tmp_path):
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "x").exists()  # nothing is written for input that is refused


def test_sweep_plans_with_the_checkpoints_under_a_given_root(small_ckpt, tmp_path):
    store = tmp_path / "episodes.jsonl"
    args = ("sweep", "--preset", "small", "--tasks", "pointmaze-medium", "--methods", "mctd", "--task-ids", "1",
            "--seeds", "0", "--set", "mctd.max_search=3", "--store", str(store))
    out = run(*args, "--checkpoints", str(small_ckpt.parent.parent), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "1 episodes" in out.stdout and len(store.read_text().splitlines()) == 1
    empty = run(*args, "--checkpoints", str(tmp_path / "none"), cwd=tmp_path)
    assert "no 'small' checkpoint for pointmaze-medium: MCTD skipped" in empty.stdout
