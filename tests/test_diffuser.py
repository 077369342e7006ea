import json

import numpy as np
import pytest
import torch

from mctd.checkpoints import preset_dataset, train_checkpoint
from mctd.config import load_preset
from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.training import prepare
from mctd.errors import ConfigError
from mctd.diffusion.unet import TemporalUNet, UNetConfig
from mctd.diffusion.sampling import sample_plans
from mctd.planners.diffuser import GOAL_FRAMES, Diffuser
from mctd.planners.registry import build_planner, model_preset
from mctd.tasks import get_task
from tests.helpers import ScriptedTask


@pytest.mark.parametrize("frames", [101, 201, 501, 1001])  # context + sparse/dense plans of each maze
def test_unet_keeps_the_shape_for_every_horizon(frames):
    net = TemporalUNet(UNetConfig(token_dim=2))
    x, levels = torch.randn(2, frames, 2), torch.randint(0, 256, (2, frames))
    out = net(x, levels)
    assert out.shape == (2, frames, 2)
    moved = x.clone()
    moved[:, -1] += 1.0  # the last frame reaches the output: nothing is lost to padding or cropping
    assert not torch.allclose(net(moved, levels)[:, -1], out[:, -1])


def test_paper_unet_size_and_single_noise_level():
    net = TemporalUNet(UNetConfig(token_dim=2))
    assert 3.0e6 < sum(p.numel() for p in net.parameters()) < 4.5e6
    x = torch.randn(1, 101, 2)
    a = net(x, torch.full((1, 101), 100))
    b = net(x, torch.cat([torch.zeros(1, 1, dtype=torch.long), torch.full((1, 100), 100)], 1))
    assert torch.equal(a, b)  # only the plan tokens' (shared) level matters, not the context's label


def test_full_resolution_skip_is_an_extra_block_and_old_configs_load_unchanged():
    torch.manual_seed(0)
    small = dict(token_dim=2, channels=[8, 16, 32], time_embed_dim=16, noise_levels="per_token")
    plain, fine = TemporalUNet(UNetConfig(**small)), TemporalUNet(UNetConfig(**small, full_resolution_skip=True))
    extra = {k for k in fine.state_dict()} - {k for k in plain.state_dict()}
    assert extra and all(k.startswith("fine.") for k in extra)  # Diffuser's layout is untouched
    assert set(plain.state_dict()) == set(TemporalUNet(UNetConfig(token_dim=2, channels=[8, 16, 32],
                                                                   time_embed_dim=16)).state_dict())
    x, level = torch.randn(2, 101, 2), torch.randint(0, 1000, (2, 101))
    assert fine(x, level).shape == (2, 101, 2)
    # The new block sits on the output path: perturbing it changes the output.
    before = fine(x, level)
    with torch.no_grad():
        fine.fine.first[0].weight.add_(1.0)
    assert not torch.allclose(fine(x, level), before)


def test_per_token_unet_reads_every_token_level_and_equals_shared_at_one_level():
    torch.manual_seed(0)
    shared = TemporalUNet(UNetConfig(token_dim=2, channels=[8, 16, 32], time_embed_dim=16))
    per_token = TemporalUNet(UNetConfig(token_dim=2, channels=[8, 16, 32], time_embed_dim=16, noise_levels="per_token"))
    per_token.load_state_dict(shared.state_dict())  # same parameters: only how levels are read differs
    x = torch.randn(2, 101, 2)
    level = torch.full((2, 101), 300)
    torch.testing.assert_close(per_token(x, level), shared(x, level))  # pooling equal embeddings: exact
    first = level.clone()
    first[:, :10] = 0  # the first ten frames nearly clean
    diff = (per_token(x, first) - per_token(x, level)).abs().amax(-1)
    assert diff[:, :10].min() > 0  # their own outputs respond to their own level
    assert torch.equal(shared(x, first), shared(x, level))  # the shared U-Net reads the last token's only


def test_unet_noise_levels_come_from_training_and_are_validated(data_root):
    with pytest.raises(ConfigError, match="unknown denoiser.noise_levels 'frame'.*shared, per_token"):
        UNetConfig(token_dim=2, noise_levels="frame")
    with pytest.raises(ConfigError, match="derived from train.noise_levels"):
        load_preset("cpu_unet", {"denoiser.noise_levels": "per_token"})
    for noise_levels in ("shared", "per_token"):
        preset = load_preset("diffuser_small", {"train.noise_levels": noise_levels})
        den, cfg = prepare(preset, preset_dataset(preset, "pointmaze-medium", data_root, progress=False))
        assert den.noise_levels == cfg["denoiser"]["noise_levels"] == noise_levels


def test_diffusion_forcing_unet_trains_and_mctd_plans_frame_tokens(tmp_path, data_root):
    """cpu_unet's recipe at toy size: per-token levels on the U-Net, one frame per token; MCTD's
    pyramid then runs over every planned frame."""
    preset = load_preset("diffuser_small", {"train.noise_levels": "per_token", "train.loss_weighting": "min_snr",
                                            "train.pyramid_fraction": 0.5, "schedule.stabilization_step": 2})
    train_checkpoint(preset, "pointmaze-medium", tmp_path / "df_unet", data_root, progress=False)
    model = PlanDenoiser.load(tmp_path / "df_unet")
    assert model.native_schedule == "pyramid" and model.plan_tokens == model.plan_frames == 100
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    planner, _, _ = build_planner("mctd", model, task, {"max_search": 3})
    assert planner.matrix.shape == (10 + 99 + 1, 100)  # K + slope (T - 1) + 1 rows, one column per frame
    start, goal = task.task_start_goal(1)
    res = planner.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(0))
    assert res.plan.shape[1] == 2 and 1 <= len(res.plan) <= 100 and res.searches == 3


@pytest.fixture(scope="module")
def setup(diffuser_ckpt):
    model = PlanDenoiser.load(diffuser_ckpt)
    return model, get_task("pointmaze-medium", frame_stride=model.frame_stride)


def test_diffuser_training_loss_falls(diffuser_ckpt):
    log = [json.loads(x)["loss"] for x in (diffuser_ckpt / "train_log.jsonl").read_text().splitlines()]
    assert log[-1] < 0.8 * log[0]


def test_goal_inpainting_keeps_the_goal_exactly(setup):
    model, task = setup
    goal = np.array([20.0, 20.0])
    res = Diffuser(model, goal_inpainting=True).plan(task, np.zeros(4), goal, torch.Generator().manual_seed(0))
    np.testing.assert_allclose(res.plan[-1], goal, atol=1e-5)


def test_kept_goal_frame_holds_the_first_plans_arrival_and_at_the_start_is_diffusers(setup):
    model, task = setup
    start, goal = torch.zeros(1, 2), torch.tensor([[20.0, 20.0]])
    last, kept = (Diffuser(model, goal_inpainting=True, goal_frame=g) for g in GOAL_FRAMES)
    assert kept.goal_hold_from(0) == model.plan_frames - 1 and last.goal_hold_from(500) == -1
    first = [kept.plan(task, np.zeros(4), goal[0].numpy(), torch.Generator().manual_seed(0)).plan,
             last.plan(task, np.zeros(4), goal[0].numpy(), torch.Generator().manual_seed(0)).plan]
    np.testing.assert_array_equal(*first)  # the first plan is Diffuser's own
    k = kept.goal_hold_from(10 * model.frame_stride)  # 10 frames' worth of steps later
    assert k == model.plan_frames - 11
    plan, own_end = (sample_plans(model, start, None, 0.0, "full_sequence", eta=1.0, inpaint_goal=goal,
                                  generator=torch.Generator().manual_seed(0), inpaint_from=at)[0] for at in (k, -1))
    np.testing.assert_allclose(plan[k:], goal.expand(11, 2), atol=1e-5)  # arrives 10 frames sooner, then stays
    assert float((own_end[k:-1] - goal).norm(dim=1).min()) > 0.1           # held only by inpaint_from
    assert kept.goal_hold_from(10 ** 6) == 0
    with pytest.raises(ConfigError, match="goal_frame 'first'.*last, kept"):
        Diffuser(model, goal_inpainting=True, goal_frame="first")
    with pytest.raises(ConfigError, match="goal_frame 'kept' needs goal_inpainting"):
        Diffuser(model, goal_frame="kept")


def test_random_search_returns_the_highest_scoring_sample(setup):
    model, task = setup
    scores = [0.2, 0.9, 0.1, 0.9, 0.4, 0.5]  # 5 samples, then the final rating of the winner

    scripted = ScriptedTask(task, scores)
    planner = Diffuser(model, samples=5, scale_set=[0.01, 0.3], batch=2)
    res = planner.plan(scripted, np.zeros(4), np.array([20.0, 20.0]), torch.Generator().manual_seed(0))
    np.testing.assert_array_equal(scripted.seen[5], scripted.seen[1])  # first of the tied best
    assert res.searches == 5 and len(res.info["scales"]) == 5
    assert all(min(abs(v - 0.01), abs(v - 0.3)) < 1e-6 for v in res.info["scales"])


def test_nfe_accounting_of_each_diffuser_baseline(setup):
    model, task = setup
    k = model.schedule.sampling_steps
    for method, samples in (("diffuser", 1), ("diffuser_inpainting", 1), ("diffuser_random_search", 7)):
        planner, horizon, params = build_planner(method, model, task, {"samples": samples})
        res = planner.plan(task, np.zeros(4), np.array([20.0, 20.0]), torch.Generator().manual_seed(1))
        assert res.nfe == samples * k, method
    assert build_planner("diffuser_replanning", model, task)[1] == 50
    assert model_preset("diffuser", "cpu") == "diffuser_cpu" and model_preset("mctd", "cpu") == "cpu"
    # A variant of cpu plans Diffuser with cpu's twin; a lineage without one names its own.
    assert model_preset("diffuser", "cpu_clean_context") == "diffuser_cpu"
    assert model_preset("diffuser_replanning", "cpu_unet_long") == "diffuser_cpu_unet_long"


def test_more_denoising_steps_is_a_budget_knob(setup):
    from mctd.errors import ConfigError

    model, task = setup
    for steps in (3, model.schedule.timesteps):
        planner, _, _ = build_planner("diffuser", model, task, {"sampling_steps": steps})
        res = planner.plan(task, np.zeros(4), np.array([20.0, 20.0]), torch.Generator().manual_seed(0))
        assert res.nfe == steps and np.isfinite(res.plan).all()
    assert model.schedule.sampling_steps != 3  # the shared checkpoint model is left as it was
    with pytest.raises(ConfigError, match=f"1..{model.schedule.timesteps}.*got 0"):
        model.with_sampling_steps(0)


def test_native_schedule_follows_the_training_noise_levels(setup, small_ckpt):
    model, _ = setup
    assert model.native_schedule == "full_sequence"
    assert PlanDenoiser.load(small_ckpt).native_schedule == "pyramid"


def test_quality_report_of_a_diffuser_checkpoint(diffuser_ckpt):
    from mctd.eval.quality_report import quality_rows, run_quality

    summary, plans = run_quality(diffuser_ckpt, samples=4, with_plans=True)
    assert plans["unguided"].shape == (4, 100, 2) and summary["preset"] == "diffuser_small"
    rows = quality_rows(summary, plans)
    assert {r["method"] for r in rows} == {"Diffuser sample"} and all(0 <= r["mean"] <= 1 for r in rows)
    # one sample per task id 1..4: the per-task breakdown is each sample's outcome
    assert sorted(summary["per_task"]) == ["1", "2", "3", "4"]
    assert [summary["per_task"][str(i)]["valid"] for i in (1, 2, 3, 4)] == plans["valid"].tolist()
    # the wall touches list exactly the plans that are not wall-free, each under its task id
    assert [t["sample"] for t in summary["wall_touches"]] == [n for n, f in enumerate(plans["wall_free"]) if not f]
    assert all(t["task_id"] == t["sample"] + 1 and 0 <= t["frame"] < 100 for t in summary["wall_touches"])
    shallow = sum(t["depth"] < 0.5 for t in summary["wall_touches"]) / 4
    assert summary["shallow_touch"] == shallow <= 1 - summary["wall_free"]


def test_quality_eta_is_reported_and_changes_the_samples(diffuser_ckpt):
    from mctd.eval.quality_report import quality_rows, run_quality

    base, base_plans = run_quality(diffuser_ckpt, samples=2, with_plans=True)
    again = run_quality(diffuser_ckpt, samples=2, with_plans=True)[1]
    noisy, noisy_plans = run_quality(diffuser_ckpt, samples=2, with_plans=True, eta=1.0)
    np.testing.assert_array_equal(base_plans["unguided"], again["unguided"])  # seeded
    assert not np.allclose(base_plans["unguided"], noisy_plans["unguided"])   # eta 1 adds fresh noise per step
    assert base["eta"] == 0.0 and noisy["eta"] == 1.0
    assert "DDIM eta 1" in quality_rows(noisy, noisy_plans)[0]["setting"]
    assert "eta" not in quality_rows(base, base_plans)[0]["setting"]


def test_quality_sampling_steps_and_seed_are_reported_and_used(diffuser_ckpt):
    from mctd.eval.quality_report import quality_rows, run_quality

    base, base_plans = run_quality(diffuser_ckpt, samples=2, with_plans=True, eta=1.0)
    fewer, fewer_plans = run_quality(diffuser_ckpt, samples=2, with_plans=True, eta=1.0, sampling_steps=3)
    reseeded = run_quality(diffuser_ckpt, samples=2, with_plans=True, eta=1.0, seed=1)[1]
    assert base["sampling_steps"] is None and fewer["sampling_steps"] == 3
    assert not np.allclose(base_plans["unguided"], fewer_plans["unguided"])
    assert not np.allclose(base_plans["unguided"], reseeded["unguided"])      # new noise, same starts
    np.testing.assert_array_equal(base_plans["start"], reseeded["start"])
    assert "3 DDIM steps" in quality_rows(fewer, fewer_plans)[0]["setting"]
    assert "DDIM steps" not in quality_rows(base, base_plans)[0]["setting"]
