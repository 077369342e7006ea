import json
import subprocess
import sys

import pytest

from mctd.__main__ import main


class Ran:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


@pytest.fixture
def run(capsys, monkeypatch):
    """`python -m mctd ARGS` in this process (its exit status, stdout, stderr), from folder `cwd`."""
    def call(*args, cwd=None):
        if cwd is not None:
            monkeypatch.chdir(cwd)
        capsys.readouterr()
        code = main(list(args))
        out = capsys.readouterr()
        return Ran(code, out.out, out.err)
    return call


def test_the_command_line_exits_with_main_s_status(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mctd", "generate", "tiny"], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert done.returncode == 2 and "unknown maze 'tiny'" in done.stderr and "Traceback" not in done.stderr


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
def test_bad_input_exits_2_with_a_message_naming_the_problem(args, message, tmp_path, run):
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert message in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "x").exists()  # nothing is written for input that is refused


def test_sweep_plans_with_the_checkpoints_under_a_given_root(small_ckpt, tmp_path, run):
    store = tmp_path / "episodes.jsonl"
    args = ("sweep", "--preset", "small", "--tasks", "pointmaze-medium", "--methods", "mctd", "--task-ids", "1",
            "--seeds", "0", "--set", "mctd.max_search=3", "--store", str(store))
    out = run(*args, "--checkpoints", str(small_ckpt.parent.parent), cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "1 episodes" in out.stdout and len(store.read_text().splitlines()) == 1
    empty = run(*args, "--checkpoints", str(tmp_path / "none"), cwd=tmp_path)
    assert "no 'small' checkpoint for pointmaze-medium: MCTD skipped" in empty.stdout
    assert empty.returncode == 1 and "skipped for want of a checkpoint: small/pointmaze-medium" in empty.stderr


@pytest.mark.parametrize("flag,value,message", [
    ("--preset", "nosuchpreset", "unknown preset 'nosuchpreset'; valid choices: cpu, "),
    ("--tasks", "pointmaze-nosuch", "unknown task 'pointmaze-nosuch'; valid choices: pointmaze-medium, pointmaze-large"),
    ("--methods", "nosuchmethod", "unknown method 'nosuchmethod'; valid choices: diffusion_forcing, mctd"),
])
def test_sweep_with_an_unknown_name_exits_2_before_writing(flag, value, message, tmp_path, capsys):
    args = dict(preset="small", tasks="pointmaze-medium", methods="mctd")
    args[flag[2:]] = value
    store = tmp_path / "out" / "episodes.jsonl"
    argv = ["sweep", *(x for k, v in args.items() for x in (f"--{k}", v)), "--store", str(store)]
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_train_stop_at_and_init_root(tmp_path, data_root, capsys):
    log = lambda d: [json.loads(x)["step"] for x in (d / "train_log.jsonl").read_text().splitlines()]  # noqa: E731
    first = tmp_path / "models" / "small" / "pointmaze-medium"
    common = ["--task", "pointmaze-medium", "--root", str(data_root)]
    assert main(["train", "--preset", "small", *common, "--out", str(first), "--stop-at", "30"]) == 0
    assert "step 30 of 60" in capsys.readouterr().out and (first / "train_state.pt").exists()
    # The next stage resumes from the stopped run, read from --init-root; not found where it is not.
    more = ["train", "--preset", "small", *common, "--set", "train.init_from=small", "--set", "train.steps=40"]
    assert main([*more, "--out", str(tmp_path / "elsewhere"), "--init-root", str(tmp_path / "none")]) == 2
    assert "set train.init_mode=warm_start" in capsys.readouterr().err and not (tmp_path / "elsewhere").exists()
    second = tmp_path / "models" / "small_more" / "pointmaze-medium"
    assert main([*more, "--out", str(second), "--init-root", str(tmp_path / "models")]) == 0
    assert "step 40 of 40" in capsys.readouterr().out and log(second) == [10, 20, 30, 40]
    assert main(["train", "--preset", "small", *common, "--out", str(first)]) == 0  # the stopped run goes on
    assert log(first) == [10, 20, 30, 40, 50, 60]


@pytest.mark.parametrize("args, message", [
    (["--seeds", "-1"], "seeds must be whole numbers in 0..4294966, got -1"),
    (["--task-ids", "6"], "unknown task id 6; valid choices: 1, 2, 3, 4, 5"),
    (["--set", "mctd.eta=abc"], "mctd parameter eta must be a float, got 'abc'"),
    (["--set", "mctd.max_search=1.5"], "mctd parameter max_search must be an int, got 1.5"),
    (["--set", "mctd.subplans=two"], "mctd parameter subplans must be an int or None, got 'two'"),
])
def test_sweep_refuses_bad_values_with_exit_2_and_writes_nothing(tmp_path, capsys, args, message):
    from mctd.__main__ import main

    store = tmp_path / "episodes.jsonl"
    code = main(["sweep", "--preset", "cpu", "--tasks", "pointmaze-medium", "--methods", "mctd", "--task-ids", "1",
                 "--store", str(store), *args])
    assert code == 2 and message in capsys.readouterr().err and not store.exists()


def test_a_named_setting_is_the_tables_overrides_and_a_bad_name_is_refused(tmp_path, run):
    from mctd.planners.registry import MCTD_SETTINGS, setting_overrides

    got = setting_overrides("fast", ["parallel_mctd", "diffuser"], {"parallel_mctd": {"eta": 0.5}})
    assert got == {"parallel_mctd": dict(MCTD_SETTINGS["fast"], eta=0.5)}  # the explicit --set wins
    out = run("sweep", "--preset", "cpu", "--tasks", "pointmaze-medium", "--methods", "mctd", "--setting", "turbo",
              "--store", str(tmp_path / "s.jsonl"), cwd=tmp_path)
    assert out.returncode == 2 and "unknown MCTD setting 'turbo'; valid choices: paper, algorithm1, tuned, fast" in out.stderr
    out = run("sweep", "--preset", "cpu", "--tasks", "pointmaze-medium", "--methods", "diffuser", "--setting", "tuned",
              "--store", str(tmp_path / "s.jsonl"), cwd=tmp_path)
    assert out.returncode == 2 and "is for the tree planners" in out.stderr and not (tmp_path / "s.jsonl").exists()
