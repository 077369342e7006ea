import json

import numpy as np
import pytest
import torch

from mctd.checkpoints import train_checkpoint
from mctd.config import load_preset
from mctd.diffusion import checkpoint
from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.sampling import denoise, initial_noise, sample_plans, scheduling_matrix
from mctd.diffusion.tokens import context_token, to_frames, to_tokens
from mctd.diffusion.transformer import DenoiserConfig, DFTransformer
from mctd.errors import ConfigError


def test_paper_sized_transformer_has_about_2_4m_parameters():
    net = DFTransformer(DenoiserConfig(token_dim=20))
    assert 2.3e6 < sum(p.numel() for p in net.parameters()) < 2.5e6
    out = net(torch.randn(3, 51, 20), torch.randint(0, 1000, (3, 51)))
    assert out.shape == (3, 51, 20)


def test_tokens_round_trip_and_context_repeats_start():
    frames = torch.randn(2, 30, 2)
    tok = to_tokens(frames, 10)
    assert tok.shape == (2, 3, 20)
    assert torch.equal(to_frames(tok, 2), frames)
    assert torch.equal(tok[0, 1, :2], frames[0, 10])
    ctx = context_token(torch.tensor([[1.0, 2.0]]), 10)
    assert ctx.shape == (1, 1, 20) and torch.equal(to_frames(ctx, 2)[0], torch.tensor([[1.0, 2.0]] * 10))
    with pytest.raises(ConfigError, match="not a multiple of frame_stack = 10"):
        to_tokens(torch.randn(1, 25, 2), 10)


def test_pyramid_matrix_is_causal_and_ends_clean():
    m = scheduling_matrix("pyramid", tokens=5, sampling_steps=50)
    assert m.shape == (55, 5)
    assert (m[0] == 50).all() and (m[-1] == 0).all()
    assert (m[:, :-1] <= m[:, 1:]).all()          # earlier tokens are never noisier
    assert m[20].tolist() == [30, 31, 32, 33, 34]  # level = clip(50 + t - m, 0, 50)
    f = scheduling_matrix("full_sequence", tokens=5, sampling_steps=50)
    assert f.shape == (51, 5) and (f[:, 0:1] == f).all()
    with pytest.raises(ConfigError, match="pyramid, full_sequence"):
        scheduling_matrix("zigzag", 5, 50)


def test_pyramid_slope_spreads_adjacent_tokens_and_keeps_the_release_rows_at_a_stride_of_five():
    m = scheduling_matrix("pyramid", tokens=10, sampling_steps=50, slope=5)
    assert m.shape == (50 + 5 * 9 + 1, 10)         # 96 rows: ~ the release's 100 for 50 dense tokens
    assert (m[0] == 50).all() and (m[-1] == 0).all() and (m[-2] != 0).any()
    assert m[60].tolist() == [0, 0, 0, 5, 10, 15, 20, 25, 30, 35]  # clip(50 + 5 t - m, 0, 50)
    assert torch.equal(scheduling_matrix("pyramid", 10, 50, slope=1), scheduling_matrix("pyramid", 10, 50))
    with pytest.raises(ConfigError, match="pyramid_slope must be >= 1, got 0"):
        scheduling_matrix("pyramid", 10, 50, slope=0)


def test_loss_falls_on_a_tiny_dataset(small_ckpt):
    log = [json.loads(line) for line in (small_ckpt / "train_log.jsonl").read_text().splitlines()]
    assert log[-1]["step"] == load_preset("small").train.steps
    assert log[-1]["loss"] < 0.5 * log[0]["loss"]


def test_checkpoint_round_trip_plans_without_the_dataset(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    cfg = model.config
    assert cfg["data"]["recipe"]["maze"] == "medium" and cfg["data"]["frame_stride"] == 5
    assert model.plan_tokens == 10 and model.state_dim == 2
    state = torch.load(small_ckpt / "train_state.pt", weights_only=False)
    # model.safetensors holds exactly the trained weights.
    for k, v in model.net.state_dict().items():
        assert torch.equal(v, state["net"][k]), k
    np.testing.assert_allclose(model.mean.numpy(), cfg["normalisation"]["mean"], rtol=1e-6)


def test_eta0_sampling_is_deterministic_and_seed_dependent(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    start = torch.zeros(2, 2)
    a = sample_plans(model, start, generator=torch.Generator().manual_seed(0))
    b = sample_plans(model, start, generator=torch.Generator().manual_seed(0))
    c = sample_plans(model, start, generator=torch.Generator().manual_seed(1))
    assert torch.equal(a, b) and not torch.allclose(a, c)
    assert a.shape == (2, 100, 2)


def test_denoise_row_skipping_reaches_the_same_row_with_fewer_calls(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    matrix = scheduling_matrix("pyramid", model.plan_tokens, model.schedule.sampling_steps)
    x = initial_noise(model, 1, torch.Generator().manual_seed(0))
    ctx = model.start_token(torch.zeros(1, 2))
    model.nfe = 0
    full = denoise(model, x, ctx, matrix, 0, matrix.shape[0] - 1)
    n_full, model.nfe = model.nfe, 0
    jumpy = denoise(model, x, ctx, matrix, 0, matrix.shape[0] - 1, row_stride=5)
    assert n_full == matrix.shape[0] - 1 == 29 and model.nfe == 6  # rows 0, 5, ..., 25, then 29
    # the same as denoising through the sub-matrix of the rows it visits, one step each
    visited = matrix[list(range(0, 29, 5)) + [29]]
    through = denoise(model, x, ctx, visited, 0, visited.shape[0] - 1)
    assert torch.allclose(jumpy, through, atol=1e-6) and not torch.allclose(jumpy, full, atol=1e-3)
    # Rows that keep a token at pure noise leave it untouched.
    part = denoise(model, x, ctx, matrix, 0, 3)
    untouched = matrix[3] == matrix[0]
    assert untouched.any() and torch.equal(part[:, untouched], x[:, untouched])


def test_guidance_pulls_plans_toward_the_goal(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    from mctd.planners.guidance import goal_guidance
    from mctd.tasks import get_task

    task = get_task("pointmaze-medium", frame_stride=5)
    start, goal = torch.zeros(4, 2), torch.full((4, 2), 20.0)
    guide = goal_guidance(task, model, start, goal)
    plain = sample_plans(model, start, generator=torch.Generator().manual_seed(0))
    pulled = sample_plans(model, start, guide, 5.0, generator=torch.Generator().manual_seed(0))
    dist = lambda p: torch.linalg.vector_norm(p - goal[:, None], dim=-1).mean()  # noqa: E731
    assert dist(pulled) < dist(plain)


def test_resume_gives_the_same_next_loss_as_an_uninterrupted_run(tmp_path, data_root):
    preset = load_preset("small", {"train.steps": 40, "train.checkpoint_every": 20, "train.log_every": 1})
    train_checkpoint(preset, "pointmaze-medium", tmp_path / "a", data_root, progress=False)
    train_checkpoint(preset, "pointmaze-medium", tmp_path / "b", data_root, progress=False, max_steps=20)
    train_checkpoint(preset, "pointmaze-medium", tmp_path / "b", data_root, progress=False)
    la = [json.loads(x)["loss"] for x in (tmp_path / "a" / "train_log.jsonl").read_text().splitlines()]
    lb = [json.loads(x)["loss"] for x in (tmp_path / "b" / "train_log.jsonl").read_text().splitlines()]
    assert len(la) == len(lb) == 40
    assert la[20] == pytest.approx(lb[20], rel=1e-5) and la[-1] == pytest.approx(lb[-1], rel=1e-4)


def test_resume_refuses_another_model_config(tmp_path, data_root):
    train_checkpoint(load_preset("small", {"train.steps": 2}), "pointmaze-medium", tmp_path, data_root, progress=False)
    with pytest.raises(ValueError, match="another model or data config"):
        train_checkpoint(load_preset("small", {"denoiser.layers": 1}), "pointmaze-medium", tmp_path, data_root, progress=False)


def test_truncated_checkpoint_gives_a_clear_error(small_ckpt, tmp_path):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(small_ckpt, bad)
    raw = (bad / "model.safetensors").read_bytes()
    (bad / "model.safetensors").write_bytes(raw[: len(raw) // 3])
    with pytest.raises(ConfigError, match="truncated or corrupt"):
        PlanDenoiser.load(bad)
    (bad / "config.json").write_text("{\"denoiser\": ")
    with pytest.raises(ConfigError, match="config.*truncated or corrupt"):
        PlanDenoiser.load(bad)
    with pytest.raises(ConfigError, match="no checkpoint"):
        checkpoint.read_config(tmp_path / "nothing")


def test_resume_drops_log_lines_written_after_the_last_checkpoint(tmp_path, data_root):
    preset = load_preset("small", {"train.steps": 30, "train.checkpoint_every": 20, "train.log_every": 5})
    train_checkpoint(preset, "pointmaze-medium", tmp_path, data_root, progress=False, max_steps=20)
    with open(tmp_path / "train_log.jsonl", "a") as f:  # a killed run logged steps 25 past its checkpoint
        f.write(json.dumps(dict(step=25, loss=9.9)) + "\n")
    train_checkpoint(preset, "pointmaze-medium", tmp_path, data_root, progress=False)
    steps = [json.loads(x)["step"] for x in (tmp_path / "train_log.jsonl").read_text().splitlines()]
    assert steps == [5, 10, 15, 20, 25, 30]


class PosteriorMean(torch.nn.Module):
    """E[x0 | x_t] = sqrt(abar_t) x_t: the exact denoiser for unit-variance Gaussian data."""

    def __init__(self, schedule):
        super().__init__()
        self.schedule, self.grad_calls = schedule, 0

    def forward(self, x, label):
        self.grad_calls += int(torch.is_grad_enabled() and x.requires_grad)
        return self.schedule.alpha_bar(label)[..., None].sqrt() * x


def posterior_mean_model():
    from mctd.diffusion.schedule import NoiseSchedule

    sched = NoiseSchedule("linear", 1000, 10)
    return PlanDenoiser(net=PosteriorMean(sched), schedule=sched, frame_stack=2, frame_stride=1, horizon=8,
                        mean=torch.zeros(2), std=torch.ones(2))


@pytest.mark.parametrize("schedule", ["pyramid", "full_sequence"])
def test_x0_guidance_gradient_is_exact_for_the_posterior_mean_and_skips_the_backward_pass(schedule):
    model = posterior_mean_model()
    goal = torch.tensor([[3.0, -2.0]])

    def guide(frames, idx):
        return ((frames - goal) ** 2).sum(dim=(1, 2))

    start = torch.zeros(2, 2)
    out = {}
    for mode in ("network", "x0"):
        model.net.grad_calls = 0
        gen = torch.Generator().manual_seed(3)
        out[mode] = sample_plans(model, start, guide, 0.05, schedule, generator=gen, guidance_gradient=mode)
        out[mode + "_grad_calls"] = model.net.grad_calls
    unguided = sample_plans(model, start, None, 0.0, schedule, generator=torch.Generator().manual_seed(3))
    assert torch.allclose(out["network"], out["x0"], atol=1e-5)
    assert (out["x0"] - unguided).abs().max() > 0.1           # guidance did move the plans
    assert out["network_grad_calls"] > 0 and out["x0_grad_calls"] == 0
    with pytest.raises(ConfigError, match="guidance_gradient.*'jacobian'.*network.*x0"):
        sample_plans(model, start, guide, 0.05, schedule, guidance_gradient="jacobian")


def test_gradient_every_reuses_the_last_guidance_gradient_between_backward_passes():
    model = posterior_mean_model()
    goal = torch.tensor([[3.0, -2.0]])

    def guide(frames, idx):
        return ((frames - goal) ** 2).sum(dim=(1, 2))

    matrix = scheduling_matrix("full_sequence", model.plan_tokens, model.schedule.sampling_steps)
    steps = matrix.shape[0] - 1
    x = initial_noise(model, 2, torch.Generator().manual_seed(0))
    ctx = model.start_token(torch.zeros(2, 2))
    out = {}
    for n in (1, 2, 3):
        model.net.grad_calls = 0
        out[n] = denoise(model, x, ctx, matrix, 0, steps, guide, 0.05, gradient_every=n)
        assert model.net.grad_calls == -(-steps // n)            # one backward pass per n steps
    unguided = denoise(model, x, ctx, matrix, 0, steps)
    assert torch.equal(out[1], denoise(model, x, ctx, matrix, 0, steps, guide, 0.05))
    effect = (out[1] - unguided).norm()
    for n in (2, 3):
        assert 0 < (out[n] - out[1]).norm() < 0.5 * effect     # a stale gradient, still the same pull
    with pytest.raises(ValueError, match="gradient_every must be >= 1.*0"):
        denoise(model, x, ctx, matrix, 0, steps, guide, 0.05, gradient_every=0)


def test_pyramid_training_levels_are_rows_of_the_scheduling_matrix():
    from mctd.diffusion.schedule import NoiseSchedule
    from mctd.diffusion.training import pyramid_steps

    sched = NoiseSchedule("linear", 1000, 50)
    steps = pyramid_steps(sched, 400, 10, torch.Generator().manual_seed(0))
    rows = {tuple(r) for r in sched.step_of(scheduling_matrix("pyramid", 10, 50)).tolist()}
    drawn = {tuple(r) for r in steps.tolist()}
    assert drawn <= rows and len(drawn) > 40                  # 60 rows in all, most of them drawn
    assert (steps[:, :-1] <= steps[:, 1:]).all()              # earlier tokens never noisier
    assert (steps == -1).any() and (steps == 999).any()       # clean and pure-noise tokens both occur


def test_pyramid_fraction_changes_the_loss_and_is_validated(small_ckpt):
    from mctd.config import load_preset
    from mctd.diffusion.schedule import NoiseSchedule
    from mctd.diffusion.training import diffusion_forcing_loss

    model = PlanDenoiser.load(small_ckpt)
    sched = NoiseSchedule("linear", 1000, 20)
    x0 = torch.randn(16, 1 + model.plan_tokens, 20)
    losses = [float(diffusion_forcing_loss(model.net, sched, x0, load_preset("small", {"train.pyramid_fraction": f}).train,
                                           torch.Generator().manual_seed(0))) for f in (0.0, 0.0, 1.0)]
    assert losses[0] == losses[1] and losses[0] != losses[2]
    with pytest.raises(ConfigError, match=r"pyramid_fraction must be in \[0, 1\], got 1.5"):
        load_preset("small", {"train.pyramid_fraction": "1.5"})


def test_init_from_resumes_another_checkpoint_like_an_uninterrupted_run(tmp_path, data_root):
    base = load_preset("small", {"train.steps": 20, "train.checkpoint_every": 20, "train.log_every": 1})
    more = load_preset("small", {"train.steps": 30, "train.checkpoint_every": 10, "train.log_every": 1,
                                 "train.init_from": "small"})
    whole = load_preset("small", {"train.steps": 30, "train.checkpoint_every": 10, "train.log_every": 1})
    train_checkpoint(base, "pointmaze-medium", tmp_path / "small" / "pointmaze-medium", data_root, progress=False)
    cfg = train_checkpoint(more, "pointmaze-medium", tmp_path / "small_more" / "pointmaze-medium", data_root,
                           progress=False, init_root=tmp_path)
    train_checkpoint(whole, "pointmaze-medium", tmp_path / "whole", data_root, progress=False)
    log = lambda d: [json.loads(x) for x in (d / "train_log.jsonl").read_text().splitlines()]  # noqa: E731
    cont, ref = log(tmp_path / "small_more" / "pointmaze-medium"), log(tmp_path / "whole")
    assert cfg["step"] == 30 and [x["step"] for x in cont] == list(range(1, 31))  # the source's 20 lines + 10 new
    assert cont[25]["loss"] == pytest.approx(ref[25]["loss"], rel=1e-5)          # = one uninterrupted run
    with pytest.raises(ConfigError, match="unknown train.init_from 'cpu2'.*cpu_pyramid"):
        load_preset("small", {"train.init_from": "cpu2"})


def test_resume_without_the_sources_train_state_is_refused_naming_warm_start(tmp_path, data_root):
    src = tmp_path / "small" / "pointmaze-medium"
    train_checkpoint(load_preset("small", {"train.steps": 5}), "pointmaze-medium", src, data_root, progress=False)
    (src / "train_state.pt").unlink()                        # as committed: weights + config + log only
    out = tmp_path / "small_more" / "pointmaze-medium"
    with pytest.raises(ConfigError, match=r"train.init_from = 'small' \(train.init_mode = 'resume'\) needs "
                                          r".*small/pointmaze-medium/train_state.pt, which is missing; .*"
                                          r"set train.init_mode=warm_start"):
        train_checkpoint(load_preset("small", {"train.init_from": "small"}), "pointmaze-medium", out, data_root,
                         progress=False, init_root=tmp_path)
    with pytest.raises(ConfigError, match="needs .*diffuser_paper/pointmaze-medium/model.safetensors, which is missing"):
        train_checkpoint(load_preset("small", {"train.init_from": "diffuser_paper", "train.init_mode": "warm_start"}),
                         "pointmaze-medium", out, data_root, progress=False, init_root=tmp_path)
    assert not out.exists()                                  # nothing written for a refused start


def test_warm_start_takes_the_weights_only_and_goes_on_counting_from_the_sources_step(tmp_path, data_root):
    from mctd.diffusion.checkpoint import read_weights

    ema = {"train.ema_decay": 0.9}
    base = load_preset("small", {"train.steps": 20, "train.checkpoint_every": 20, "train.log_every": 1, **ema})
    warm = load_preset("small", {"train.steps": 25, "train.checkpoint_every": 5, "train.log_every": 1,
                                 "train.init_from": "small", "train.init_mode": "warm_start", **ema})
    src = tmp_path / "small" / "pointmaze-medium"
    train_checkpoint(base, "pointmaze-medium", src, data_root, progress=False)
    (src / "train_state.pt").unlink()                        # as committed: weights + config + log only
    shipped = read_weights(src)
    out = tmp_path / "small_warm" / "pointmaze-medium"
    train_checkpoint(warm, "pointmaze-medium", out, data_root, progress=False, max_steps=20, init_root=tmp_path)
    state = torch.load(out / "train_state.pt", weights_only=False)
    assert state["step"] == 20 and state["opt"]["state"] == {}  # a fresh optimiser, the source's step count
    for k, v in shipped.items():                             # raw and EMA weights both start as the shipped EMA
        assert torch.equal(state["net"][k], v) and torch.equal(state["ema"][k], v)
    cfg = train_checkpoint(warm, "pointmaze-medium", out, data_root, progress=False, init_root=tmp_path)
    steps = [json.loads(x)["step"] for x in (out / "train_log.jsonl").read_text().splitlines()]
    assert cfg["step"] == 25 and steps == list(range(1, 26))  # the source's log, then 5 steps of its own
    trained = read_weights(out)
    assert any(not torch.equal(trained[k], v) for k, v in shipped.items())  # 5 fresh-optimiser steps moved it


def test_planners_default_to_the_models_pyramid_slope(small_ckpt):
    import copy

    from mctd.planners.registry import build_planner
    from mctd.tasks import get_task

    model = PlanDenoiser.load(small_ckpt)
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    steep = copy.copy(model)
    steep.config = copy.deepcopy(model.config)
    steep.config["schedule"]["pyramid_slope"] = 3
    for method in ("mctd", "diffusion_forcing", "greedy"):
        p_flat, _, flat = build_planner(method, model, task)
        p_steep, _, params = build_planner(method, steep, task)
        assert flat["pyramid_slope"] == 1 and params["pyramid_slope"] == 3 == p_steep.pyramid_slope
        assert build_planner(method, steep, task, {"pyramid_slope": 1})[0].pyramid_slope == 1
