"""The device path (`mctd.devices`): models, schedules, guidance and the tree's batches on one device.

Every device test runs on the CPU and, where CUDA is present, on it too (skipped here otherwise):
plans and training losses on the device match the CPU's for the same seeds.
"""
import numpy as np
import pytest
import torch

from mctd import devices
from mctd.__main__ import main
from mctd.config import load_preset
from mctd.checkpoints import train_checkpoint
from mctd.diffusion.checkpoint import read_weights
from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError
from mctd.notebook import parameters
from mctd.planners.diffuser import Diffuser
from mctd.planners.diffusion_forcing import DiffusionForcing
from mctd.planners.mctd import MCTD
from mctd.tasks import get_task

DEVICES = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])


@pytest.fixture(autouse=True)
def back_to_cpu():
    yield
    devices.use("cpu")  # a test that moved the process's device leaves none behind


def test_an_unknown_device_names_the_valid_ones():
    assert devices.check_device("cpu") == torch.device("cpu")
    with pytest.raises(ConfigError, match=r"unknown device 'gpu'; valid choices: cpu, cuda, mps"):
        devices.check_device("gpu")
    with pytest.raises(ConfigError, match=r"unknown device 'xla'"):
        devices.check_device("xla")  # a torch device type the library does not run on


@pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA is present here")
def test_an_absent_gpu_is_refused_naming_what_is_here():
    with pytest.raises(ConfigError, match=r"device 'cuda:0' is not available here; valid choices on this machine: cpu"):
        devices.check_device("cuda:0")


def test_cli_and_notebook_refuse_a_bad_device_before_any_work(tmp_path, capsys):
    store = tmp_path / "episodes.jsonl"
    code = main(["sweep", "--preset", "small", "--tasks", "pointmaze-medium", "--methods", "mctd", "--store", str(store),
                 "--device", "gpu"])
    assert code == 2 and "unknown device 'gpu'" in capsys.readouterr().err and not store.exists()
    with pytest.raises(ConfigError, match="unknown device 'tpu'"):
        parameters(dict(device="tpu"), dict(device=str), injected=[])


def test_a_notebook_device_is_where_models_load(small_ckpt):
    parameters(dict(device="cpu"), dict(device=str), injected=[])
    assert devices.current() == torch.device("cpu")
    assert PlanDenoiser.load(small_ckpt).device == torch.device("cpu")


def obs_goal(task, task_id=1):
    start, goal = task.task_start_goal(task_id)
    return np.concatenate([start, np.zeros(2)]), goal


@pytest.mark.parametrize("device", DEVICES)
def test_plans_on_a_device_match_the_cpus(small_ckpt, device):
    cpu, on = PlanDenoiser.load(small_ckpt, "cpu"), PlanDenoiser.load(small_ckpt, device)
    tensors = [*on.net.parameters(), on.mean, on.std, on.schedule._abar, on.schedule.index_to_step]
    assert {t.device.type for t in tensors} == {device}
    task = get_task("pointmaze-medium", frame_stride=cpu.frame_stride)
    obs, goal = obs_goal(task)
    one_pass = (lambda m: Diffuser(m, samples=2, batch=2, eta=1.0),              # ancestral noise (eta 1)
                lambda m: DiffusionForcing(m))                                    # guided pyramid
    for make in one_pass:  # the same noise and arithmetic: the same plan up to rounding
        a = make(cpu).plan(task, obs, goal, torch.Generator().manual_seed(3))
        b = make(on).plan(task, obs, goal, torch.Generator().manual_seed(3))
        assert a.nfe == b.nfe and a.plan.shape == b.plan.shape
        np.testing.assert_allclose(a.plan, b.plan, atol=1e-2)
    # a search may branch otherwise on a rounding difference: it runs, batched, to a plan in the maze
    tree = MCTD(on, max_search=6, parallel_selections=3).plan(task, obs, goal, torch.Generator().manual_seed(3))
    assert tree.nfe > 0 and 1 <= tree.searches <= 6 and np.isfinite(tree.plan).all()


@pytest.mark.parametrize("device", DEVICES)
def test_training_on_a_device_resumes_anywhere(tmp_path, data_root, device):
    preset = load_preset("small")
    on, cpu = tmp_path / "on", tmp_path / "cpu"
    train_checkpoint(preset, "pointmaze-medium", on, data_root, progress=False, max_steps=4, device=device)
    train_checkpoint(preset, "pointmaze-medium", cpu, data_root, progress=False, max_steps=4, device="cpu")
    for name, w in read_weights(on).items():
        assert w.device.type == "cpu"
        torch.testing.assert_close(w, read_weights(cpu)[name], atol=1e-4, rtol=1e-3)
    state = torch.load(on / "train_state.pt", weights_only=False)
    assert {v.device.type for v in state["net"].values()} == {"cpu"}
    cfg = train_checkpoint(preset, "pointmaze-medium", on, data_root, progress=False, max_steps=6, device="cpu")
    assert cfg["step"] == 6  # a run begun on the device went on on the CPU
