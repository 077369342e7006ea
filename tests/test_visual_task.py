"""The visual point maze as a task: frames in, latents planned, nothing of the true state handed over;
the readouts' data (inverse-dynamics pairs, latents) and their fitting."""
import json
from types import SimpleNamespace

import gymnasium
import mujoco
import numpy as np
import pytest
import torch

from mctd.diffusion import checkpoint
from mctd.errors import ConfigError
from mctd.eval.episodes import run_episode
from mctd.planners.base import PlanResult
from mctd.tasks import get_task
from mctd.tasks import visual_data
from mctd.tasks.visual_frames import BallCompositor
from mctd.eval.cells import guidance_setting, perception_setting
from mctd.tasks.visual_pointmaze import WARP_SMOOTHING, WARP_THRESHOLD, VisualPointMaze, running_median
from mctd.visual.models import ReadoutConfig, VisualModels, dynamics_pairs, fit_readouts, maze_dir, readouts_stale
from mctd.visual.training import KIND
from mctd.visual.vae import FrameVAE, VAEConfig

TINY = VAEConfig(channels=(4, 8))


def synthetic_data(episodes, steps, seed):
    """Latents that carry the position (z[:2] = xy / 5, the rest noise) and the actions that made it."""
    rng = np.random.default_rng(seed)
    actions = np.clip(rng.normal(0, 0.6, (episodes, steps, 2)), -1, 1).astype(np.float32)
    positions = np.cumsum(0.2 * actions, axis=1) - 0.2 * actions + rng.uniform(9, 11, (episodes, 1, 2))  # before each action
    z = np.concatenate([positions / 5, rng.normal(0, 0.01, (episodes, steps, 6))], -1).astype(np.float32)
    return dict(z=z, positions=positions.astype(np.float32), actions=actions)


@pytest.fixture(scope="module")
def models_root(tmp_path_factory):
    """checkpoints/visual/-like folder: an untrained tiny VAE and readouts fitted on synthetic latents."""
    root = tmp_path_factory.mktemp("visual")
    out = maze_dir("medium", root)
    torch.manual_seed(0)
    checkpoint.save(out / "vae", FrameVAE(TINY), dict(kind=KIND, vae=TINY.to_dict(), step=0))
    fit_readouts(synthetic_data(40, 60, 0), synthetic_data(8, 60, 1), out, checkpoint.weights_id(out / "vae"), "medium",
                 ReadoutConfig(steps=800, samples=10_000))
    return root


@pytest.fixture(scope="module")
def task(models_root):
    return VisualPointMaze("medium", models_root=models_root)


def test_dynamics_targets_are_the_mean_action_over_the_stride():
    z = np.arange(2 * 7 * 1, dtype=np.float32).reshape(2, 7, 1)
    actions = np.arange(2 * 7 * 2, dtype=np.float32).reshape(2, 7, 2)
    x, y = dynamics_pairs(z, actions, 3)
    assert x.shape == (2 * 4, 3) and y.shape == (2 * 4, 2)
    assert x[0].tolist() == [0, 0, 3] and x[3].tolist() == [0, 3, 6]  # z_{-s} = z_0; (z_{t-s}, z_t, z_{t+s})
    assert y[0].tolist() == actions[0, 0:3].mean(0).tolist() and y[5].tolist() == actions[1, 1:4].mean(0).tolist()
    with pytest.raises(ConfigError, match="stride"):
        dynamics_pairs(z, actions, 0)


def test_fitted_readouts_recover_position_and_action(models_root):
    cfg = checkpoint.read_config(maze_dir("medium", models_root) / "estimator", keys=())
    assert cfg["held_out"]["mean"] < 0.05  # env units, on held-out synthetic latents
    dyn = checkpoint.read_config(maze_dir("medium", models_root) / "inverse_dynamics", keys=())
    # z[:2] moves 0.2 / 5 per unit action: from (z_t, z_{t+5}) the mean action over the 5 steps is recoverable
    assert dyn["held_out"]["mean"] < 0.2 * dyn["held_out"]["target_norm"]
    assert dyn["weights_dtype"] == "float16"


def test_latents_do_not_depend_on_batching(monkeypatch):
    vae = FrameVAE(TINY).eval()
    renderer = BallCompositor.for_maze("medium")
    positions = np.random.default_rng(0).uniform(2, 18, (3, 5, 2))
    whole = visual_data.encode_episodes(vae, renderer, positions, seed=4)
    monkeypatch.setattr(visual_data, "ENCODE_BATCH", 5)  # one episode per batch
    one_by_one = visual_data.encode_episodes(vae, renderer, positions, seed=4)
    np.testing.assert_array_equal(whole, one_by_one)
    np.testing.assert_array_equal(visual_data.encode_episodes(vae, renderer, positions[1:], seed=4, first_episode=1),
                                  whole[1:])
    assert not np.array_equal(visual_data.encode_episodes(vae, renderer, positions, seed=5), whole)


def test_mean_encoding_stores_and_plans_mu_under_its_own_recipe(task, tmp_path):
    vae = FrameVAE(TINY).eval()
    renderer = BallCompositor.for_maze("medium")
    positions = np.random.default_rng(0).uniform(2, 18, (2, 4, 2))
    means = visual_data.encode_episodes(vae, renderer, positions, seed=4, encoding="mean")
    with torch.no_grad():
        mu = vae.encode(torch.from_numpy(renderer.render_batch(positions.reshape(-1, 2))))[0].numpy()
    np.testing.assert_allclose(means.reshape(-1, TINY.latent), mu, atol=1e-6)
    np.testing.assert_array_equal(visual_data.encode_episodes(vae, renderer, positions, seed=5, encoding="mean"), means)
    vae_dir = task.models.directory / "vae"
    sampled, mean = (visual_data.latent_recipe("medium", vae_dir, encoding=e) for e in ("sample", "mean"))
    assert "encoding" not in sampled and mean == dict(sampled, encoding="mean")  # sampled recipes keep their form
    assert visual_data.latents_path(sampled, tmp_path).name.endswith("-z0.npz")
    assert visual_data.latents_path(mean, tmp_path).name.endswith("-mean.npz")
    with pytest.raises(ConfigError, match="sample, mean"):
        visual_data.latent_recipe("medium", vae_dir, encoding="median")
    with pytest.raises(ConfigError, match="sample, mean"):
        ReadoutConfig(encoding="median")
    # readouts fitted on means say so, and a recipe asking for the other latents calls them stale
    import shutil

    mean_dir = maze_dir("medium", tmp_path / "visual_cpu_mean")
    shutil.copytree(task.models.directory / "vae", mean_dir / "vae")
    fit_readouts(synthetic_data(8, 30, 0), synthetic_data(2, 30, 1), mean_dir, checkpoint.weights_id(mean_dir / "vae"),
                 "medium", ReadoutConfig(steps=5, samples=100, encoding="mean"))
    assert VisualModels.load("medium", mean_dir.parent).encoding == "mean" and readouts_stale(mean_dir, "mean") is None
    assert "fitted on 'mean' latents, the recipe asks for 'sample'" in readouts_stale(mean_dir, "sample")
    assert "--recipe cpu_mean" in str(pytest.raises(ConfigError, VisualModels.load, "large", mean_dir.parent).value)
    # the task encodes frames as its models were fitted: the mean, whatever the episode's seed
    planner_task = VisualPointMaze("medium", models_root=task.models_root)
    planner_task.models.encoding = "mean"
    env = planner_task.make_env()
    frame, _ = planner_task.reset(env, 2, seed=3)
    with torch.no_grad():
        want = planner_task.models.vae.encode(torch.from_numpy(frame)[None])[0][0].numpy()
    np.testing.assert_allclose(planner_task.planned_state(frame), want, atol=1e-6)
    planner_task.reset(env, 2, seed=4)
    np.testing.assert_allclose(planner_task.planned_state(frame), want, atol=1e-6)
    env.close()


class SpyPlanner:
    """Records what a planner is handed; plans the goal's latent for every frame."""

    def __init__(self):
        self.handed = []

    def plan(self, task, observation, goal, generator, elapsed=0):
        self.handed.append((task, observation, goal))
        return PlanResult(plan=np.repeat(np.asarray(goal)[None], 10, axis=0), nfe=0, seconds=0.0)


def reachable(obj, depth=4, seen=None):
    """Every object reachable from `obj` through attributes, containers and cached properties."""
    seen = set() if seen is None else seen
    if id(obj) in seen or depth < 0:
        return
    seen.add(id(obj))
    yield obj
    if isinstance(obj, (str, bytes, int, float, np.ndarray, torch.Tensor)):
        return
    children = list(obj.values()) if isinstance(obj, dict) else list(obj) if isinstance(obj, (list, tuple)) else []
    children += list(getattr(obj, "__dict__", {}).values())
    for child in children:
        yield from reachable(child, depth - 1, seen)


def test_the_planner_is_handed_frames_and_latents_never_the_true_state(task):
    planner = SpyPlanner()
    env = task.make_env()
    record = run_episode(task, planner, task_id=1, seed=0, open_loop_horizon=20, env=env)
    assert record["steps"] > 0 and planner.handed
    true_xy = np.asarray(env.unwrapped.get_xy())
    for handed_task, observation, goal in planner.handed:
        assert observation.dtype == np.uint8 and observation.shape == (64, 64, 3)
        assert np.asarray(goal).shape == (task.state_dim,) == (TINY.latent,)
        for obj in reachable(handed_task):
            assert not isinstance(obj, (gymnasium.Env, mujoco.MjData, mujoco.MjModel)), type(obj)
            if isinstance(obj, np.ndarray) and obj.dtype.kind in "iu" and obj.ndim == 2:
                raise AssertionError(f"an integer grid (a maze map?) of shape {obj.shape} is reachable")
        assert not any(isinstance(o, np.ndarray) and o.size == 2 and np.allclose(o, true_xy)
                       for o in reachable(handed_task))
    env.close()


def test_latents_are_seeded_by_the_episode_and_differ_between_frames(task):
    env = task.make_env()
    frame, goal = task.reset(env, 2, seed=3)
    z = task.planned_state(frame)
    moved = env.place([12.0, 8.4])
    z_moved = task.planned_state(moved)
    frame_again, goal_again = task.reset(env, 2, seed=3)   # the same episode again: the same noise
    assert np.array_equal(frame_again, frame) and np.array_equal(goal_again, goal)
    assert np.array_equal(task.planned_state(frame_again), z) and not np.array_equal(z, z_moved)
    task.reset(env, 2, seed=4)
    assert not np.array_equal(task.planned_state(frame), z)  # another seed samples another z for the frame
    env.close()


class RecordingDynamics:
    """Stands in for the inverse dynamics: records (z_{t-s}, z_t, target) and returns a fixed action."""

    def __init__(self):
        self.calls = []

    def act(self, previous, current, following):
        self.calls.append((previous, current, following))
        return np.array([0.3, -0.2])


def test_the_performer_targets_plan_frame_t_over_s_and_holds_its_action(task, monkeypatch):
    env = task.make_env()
    frame, _ = task.reset(env, 2, seed=3)
    recorder = RecordingDynamics()
    monkeypatch.setattr(task.models, "dynamics", recorder)
    plan = np.random.default_rng(0).normal(size=(3, TINY.latent))
    s, seen = task.frame_stride, []
    for t in range(4 * s + 2):  # past the plan's end
        seen.append(task.planned_state(frame))
        action = task.act(frame, plan, t)
        assert action.tolist() == [0.3, -0.2]
        frame, *_ = env.step(action)
    assert len(recorder.calls) == 5  # once every s steps, held in between
    for k, (previous, current, target) in enumerate(recorder.calls):
        assert np.array_equal(current, seen[k * s])
        assert np.array_equal(previous, seen[max(k - 1, 0) * s])   # z_{t-s}; z_{-s} = z_0
        assert np.array_equal(target, plan[min(k, len(plan) - 1)])  # plan frame t // s, then its last
    task.reset(env, 2, seed=3)                                       # a new episode forgets z_{t-s}
    task.act(frame, plan, 0)
    assert np.array_equal(recorder.calls[-1][0], recorder.calls[-1][1])
    env.close()


def test_guidance_and_evaluator_read_estimated_positions(task):
    est = task.models.estimator
    start, goal = np.array([0.6, 0.6] + [0] * 6), np.array([3.0, 3.0] + [0] * 6)
    toward = np.linspace(start, goal, 20)   # z[:2] * 5 = xy: from (3, 3) to (15, 15) in 20 frames
    assert task.goal_step(toward, start, goal) is not None
    assert task.goal_step(np.repeat(start[None], 20, 0), start, goal) is None
    assert task.warps(np.stack([start] * 5 + [goal] * 5), start)  # 17 units in one planned frame, then there
    x0 = torch.tensor(toward[None], dtype=torch.float32, requires_grad=True)
    s_t, g_t = torch.tensor(start[None]).float(), torch.tensor(goal[None]).float()
    j = task.guidance_objective(x0, s_t, g_t)
    j.sum().backward()
    assert x0.grad.abs().sum() > 0 and all(not p.requires_grad for p in est.parameters())
    # the planners hand J normalised plans; for this task goal_guidance un-normalises them first
    from mctd.planners.guidance import goal_guidance

    class Normaliser:
        device = torch.device("cpu")
        mean, std = torch.full((TINY.latent,), 0.5), torch.full((TINY.latent,), 2.0)
        normalise = lambda self, x: (x - self.mean) / self.std  # noqa: E731
        unnormalise = lambda self, x: x * self.std + self.mean  # noqa: E731

    model = Normaliser()
    guided = goal_guidance(task, model, s_t, g_t)(model.normalise(x0.detach()), torch.tensor([0]))
    assert guided.item() == pytest.approx(j.item(), rel=1e-5)
    stay = np.repeat(start[None, None], 20, 1)
    arrive = stay.copy()
    arrive[0, task.start_frames:] = goal  # J pulls the first start_frames frames to the start, the rest to the goal
    j_stay, j_arrive = (task.guidance_objective(torch.tensor(x).float(), s_t, g_t).item() for x in (stay, arrive))
    assert j_arrive < 0.5 * j_stay


def test_failed_episodes_are_classified_on_estimated_positions_against_the_mazes_walls(task):
    from mctd.sections.maze_failures import classify_episode

    def latents(points):  # the fixture's estimator reads xy = 5 z[:2]
        return np.concatenate([np.asarray(points, dtype=float) / 5, np.zeros((len(points), TINY.latent - 2))], 1)

    def episode(plan, rollout):
        return dict(plans=[dict(plan=latents(plan), start=latents([(8.0, 8.0)])[0])], goal=latents([(12.0, 12.0)])[0],
                    rollout=latents(rollout))

    def leg(a, b):  # 0.5 units a planned frame: under the ball's top speed over 5 env steps
        return np.linspace(a, b, 9)[1:]

    # medium's cell (8, 12) is a wall block, (12, 8) a corridor: two ways from (8, 8) to the goal (12, 12)
    through = np.concatenate([leg((8, 8), (8, 12)), leg((8, 12), (12, 12))])
    around = np.concatenate([leg((8, 8), (12, 8)), leg((12, 8), (12, 12))])
    stuck = np.full((20, 2), 8.0)
    found = classify_episode(task, episode(through, stuck))
    assert found["failure"] == "wall_crossing" and found["wall_cell"] == [4, 3]
    assert found["goal_frame"] == task.goal_step(latents(through), latents([(8.0, 8.0)])[0], latents([(12.0, 12.0)])[0])
    assert classify_episode(task, episode(around, stuck))["failure"] == "controller"
    assert classify_episode(task, episode(stuck, stuck))["failure"] == "no_goal_plan"


def test_the_evaluator_reads_a_running_median_so_one_stray_estimate_is_no_warp(task):
    assert running_median(np.array([[0.0], [9.0], [1.0], [2.0]]), 3)[:, 0].tolist() == [1.0, 1.0, 2.0, 2.0]  # ends: 3 rows
    assert running_median(np.array([[0.0], [9.0]]), 1)[:, 0].tolist() == [0.0, 9.0]
    assert running_median(np.array([[0.0], [9.0]]), 3)[:, 0].tolist() == [4.5, 4.5]   # fewer rows than the window
    start, goal = np.array([0.6, 0.6] + [0] * 6), np.array([3.0, 3.0] + [0] * 6)
    toward = np.linspace(start, goal, 40)   # 0.42 units a frame (z[:2] * 5 = xy)
    stray = toward.copy()
    stray[12, :2] += 1.0                    # one frame's latent read 7 units off
    jump = toward.copy()
    jump[20:, :2] += 1.0                    # from frame 20 on, 7 units away: a warp
    raw, smooth = task, task.with_evaluator(warp_smoothing=3)   # the default reads raw estimates
    assert raw.warp_smoothing == WARP_SMOOTHING == 1
    assert raw.warps(stray, start) and raw.goal_step(stray, start, goal) is None
    assert not smooth.warps(stray, start) and smooth.goal_step(stray, start, goal) == smooth.goal_step(toward, start, goal)
    assert smooth.warps(jump, start) and raw.warps(jump, start)
    assert smooth.goal_step(jump, start, goal) is None  # the goal lies past the warp
    leap = np.repeat(goal[None], 40, 0)     # every planned frame at the goal: one leap from the start
    assert smooth.warps(leap, start) and smooth.goal_step(leap, start, goal) is None   # the start is not smoothed away
    for bad in (2, 0, 3.0, True):
        with pytest.raises(ConfigError, match=f"odd number of frames >= 1, got {bad!r}"):
            smooth.with_evaluator(warp_smoothing=bad)
    # how the evaluator reads positions is part of an episode's key
    assert perception_setting(task)["evaluator"] == dict(warp_threshold=WARP_THRESHOLD, warp_smoothing=WARP_SMOOTHING,
                                                         goal_radius=2.0, revision=2)
    assert perception_setting(smooth)["evaluator"]["warp_smoothing"] == 3


def test_bad_input_names_the_choices(models_root):
    with pytest.raises(ConfigError, match="medium, large"):
        VisualPointMaze("giant")
    with pytest.raises(ConfigError, match="composite, mujoco"):
        VisualPointMaze("medium", renderer="opengl")
    with pytest.raises(ConfigError, match="odd number of frames >= 1, got 4"):
        VisualPointMaze("medium", warp_smoothing=4)
    with pytest.raises(ConfigError, match="fitted 5 apart"):
        VisualPointMaze("medium", frame_stride=1, models_root=models_root).models
    with pytest.raises(ConfigError, match="uint8 RGB frames"):
        VisualPointMaze("medium", models_root=models_root).encode(np.zeros((64, 64, 3)))
    with pytest.raises(ConfigError, match="no visual models"):
        VisualModels.load("large", models_root)
    assert get_task("visual-pointmaze-large").name == "visual-pointmaze-large"


def test_guidance_holds_the_start_for_the_releases_ten_env_steps_and_its_span_joins_the_key(models_root):
    """The release pulls its first 10 dense frames (10 env steps) to the start: 2 planned frames 5 steps apart,
    10 one apart; J at the start stays low over that span only, and the span is part of an episode's key."""
    sparse, dense = (VisualPointMaze("medium", frame_stride=s, models_root=models_root) for s in (5, 1))
    assert (sparse.start_frames, dense.start_frames) == (2, 10)
    start, goal = torch.tensor([[0.6, 0.6] + [0] * 6]).float(), torch.tensor([[3.0, 3.0] + [0] * 6]).float()
    leave_at = {k: np.repeat(goal.numpy()[None], 12, 1) for k in (1, 2, 3)}
    for k, plan in leave_at.items():
        plan[0, :k] = start.numpy()   # at the start for k planned frames, then at the goal
    j = {k: sparse.guidance_objective(torch.tensor(x).float(), start, goal).item() for k, x in leave_at.items()}
    assert j[2] < j[1] and j[2] < j[3]  # leaving after the 2 frames of the span is what J prefers
    held = VisualPointMaze("medium", models_root=models_root, start_frames=10)
    assert guidance_setting(sparse)["guidance"] == dict(start_frames=2, guidance_start_weight=20.0,
                                                        guidance_tanh_scale=2.0)
    assert guidance_setting(held)["guidance"]["start_frames"] == 10
    with pytest.raises(ConfigError, match="start_frames must be an int >= 1, got 0"):
        VisualPointMaze("medium", models_root=models_root, start_frames=0)


def test_small_mode_makes_every_model_and_plays_an_episode_from_frames(tmp_path):
    """The real path with tiny numbers: perception models (VAE, readouts) of the small recipe, latents,
    a Diffusion-Forcing model on them, one episode; its key holds the perception models' weights, and
    a denoiser is refused perception models whose VAE is not the one it learnt."""
    from mctd.eval.store import EpisodeStore
    from mctd.eval.cells import load_model_and_task
    from mctd.eval.sweep import run_sweep

    root = tmp_path / "ckpt"
    store = EpisodeStore(tmp_path / "episodes.jsonl")
    [record] = run_sweep(store, "small", ["visual-pointmaze-medium"], ["diffusion_forcing"], [1], [0],
                         checkpoints_root=root, train_if_missing=True, progress=False)
    assert record["steps"] > 0 and set(record["params"]["perception"].split(",")) >= {"vae:" + checkpoint.weights_id(
        root / "visual_small" / "pointmaze-medium" / "vae")}
    model, task = load_model_and_task("small", "visual-pointmaze-medium", root)
    assert task.models_root == root / "visual_small" and model.config["data"]["recipe"]["points"]["episodes"] == 20
    assert model.config["data"]["recipe"]["encoding"] == task.models.encoding == "mean"   # the canonical recipes' latents
    from mctd.checkpoints import get_checkpoint, latent_differences

    ckpt = get_checkpoint("small", "visual-pointmaze-medium", root)
    assert latent_differences(ckpt, "small", root) == []
    config = json.loads((ckpt / "config.json").read_text())
    config["data"]["recipe"].pop("encoding")            # as a planner of sampled latents (before the key) was
    (ckpt / "config.json").write_text(json.dumps(config))
    assert latent_differences(ckpt, "small", root) == ["data.latents"]
    with pytest.raises(ConfigError, match="learnt 'sample' latents, but the readouts .* 'mean'"):
        load_model_and_task("small", "visual-pointmaze-medium", root)
    get_checkpoint("small", "visual-pointmaze-medium", root, train_if_missing=True)   # a local one: retrained
    assert json.loads((ckpt / "config.json").read_text())["data"]["recipe"]["encoding"] == "mean"
    from mctd.sections.visual_maze import models_section

    rows = {r["metric"]: r for r in models_section("small", "medium", tmp_path / "out", root, segments=2)}
    replay = rows["replayed plans reaching their end (%)"]
    assert replay["setting"] == "small perception models; 2 validation segments of 500 steps"
    assert rows["error, mean (units)"]["setting"].endswith("; 2002 validation latents")  # 2 episodes of 1001
    assert rows["error, mean (units)"]["mean"] > 0 and rows["ball shown in reconstructions (%)"]["mean"] <= 100
    assert (tmp_path / "out" / "reconstructions_medium.png").exists() and (tmp_path / "out" / "visual_models_medium.csv").exists()
    vae_dir = root / "visual_small" / "pointmaze-medium" / "vae"
    torch.manual_seed(1)
    checkpoint.save(vae_dir, FrameVAE(VAEConfig(channels=(4, 8, 16, 32))), checkpoint.read_config(vae_dir, keys=()))
    with pytest.raises(ConfigError, match="fitted on the latents of VAE"):  # readouts and denoiser both stale
        load_model_and_task("small", "visual-pointmaze-medium", root)


def test_table3_is_the_papers_columns_with_table1s_mctd_and_the_appendix_guidance_set():
    from mctd.eval.paper_numbers import TABLE3_VISUAL
    from mctd.planners.mctd import MCTDSettings
    from mctd.sections.maze import RELEASE_MCTD
    from mctd.sections.visual_maze import TABLE3_COLUMNS, VISUAL_GUIDANCE

    assert tuple(MCTDSettings().guidance_scales) == VISUAL_GUIDANCE == (0.0, 0.1, 0.5, 1.0, 2.0)
    labels = [label for label, _, _ in TABLE3_COLUMNS]
    assert labels[:5] == list(TABLE3_VISUAL["visual-pointmaze-medium"]) and labels[5] == "Fast-MCTD (tuned)"
    assert dict(TABLE3_COLUMNS[3][2]) == RELEASE_MCTD and TABLE3_COLUMNS[4][1] == "mctd_replanning"


def test_visual_recipes_refuse_unknown_names_and_sections(tmp_path, monkeypatch):
    import mctd.visual.models as models
    from mctd.visual.models import read_recipe

    vae, train, readouts, episodes = read_recipe("small")
    assert vae.channels == (4, 8, 16, 32) and train.steps == 60 and readouts.stride == 5 and episodes == 20
    with pytest.raises(ConfigError, match="unknown visual recipe 'tiny'; valid choices: cpu, small"):
        read_recipe("tiny")
    (tmp_path / "visual").mkdir()
    (tmp_path / "visual" / "odd.yaml").write_text("vae: {}\nplanner: {}\n")
    monkeypatch.setattr(models, "PARAMS_DIR", tmp_path)
    monkeypatch.setattr(models, "visual_recipe_names", lambda: ("odd",))
    with pytest.raises(ConfigError, match="section of visual recipe 'odd': 'planner'"):
        read_recipe("odd")


def test_plan_steps_compare_a_models_one_pass_plans_with_the_datas_steps(monkeypatch):
    """The planners' measurement before planning: episodes read at the model's stride over one plan's span,
    one plan from each episode's first latent, both as estimated positions (here xy = 5 z[:2])."""
    import mctd.visual.plan_steps as plan_steps

    def latents(xy):
        xy = np.asarray(xy, dtype=float)
        return np.concatenate([xy / 5, np.zeros(xy.shape[:-1] + (6,))], -1)

    model = SimpleNamespace(frame_stride=2, plan_frames=3, native_schedule="pyramid")
    task = SimpleNamespace(estimate=lambda z: 5 * np.asarray(z)[..., :2], warp_threshold=2.5)
    # two episodes moving 0.5 a stride-2 frame along x, 7 env steps each (4 frames at stride 2: start + a plan)
    z = latents(np.stack([np.stack([np.arange(7) * 0.25, np.full(7, y)], -1) for y in (1.0, 3.0)]))
    plans = latents([[(0.5, 1.0), (4.0, 1.0), (4.5, 1.0)], [(0.5, 3.0), (1.0, 3.0), (1.5, 3.0)]])
    seen = {}

    def fake_sample(m, start, guidance, scale, schedule, generator):
        seen.update(start=start.numpy(), guidance=guidance, scale=scale, schedule=schedule)
        return torch.tensor(plans, dtype=torch.float32)

    monkeypatch.setattr(plan_steps, "sample_plans", fake_sample)
    report = plan_steps.plan_step_report(model, task, z)
    assert seen["guidance"] is None and seen["scale"] == 0.0 and seen["schedule"] == "pyramid"
    np.testing.assert_allclose(seen["start"], z[:, 0], atol=1e-6)
    assert report["data"] == pytest.approx(dict(step_median=0.5, step_p95=0.5, step_largest=0.5, first_step_median=0.5,
                                                warping=0.0), abs=1e-5)
    # plan steps: (0.5, 3.5, 0.5) and (0.5, 0.5, 0.5); one of two plans crosses the 2.5 warp threshold
    assert report["plans"]["step_largest"] == pytest.approx(3.5, abs=1e-5)
    assert report["plans"]["step_median"] == pytest.approx(0.5, abs=1e-5)
    assert report["plans"]["warping"] == 0.5
    with pytest.raises(ValueError, match="episodes of 3 frames at stride 2 are shorter than a plan"):
        plan_steps.plan_step_report(model, task, z[:, :5])
