"""Cube manipulation: the plan evaluator's rules, object-wise guidance, plan moves, datasets, performer."""
import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.performer.goal_data import FEATURE_DIM, GoalTransitions, features
from mctd.tasks import cube_data, get_dataset, get_task
from mctd.performer.cube_task import plan_moves
from mctd.tasks.cubes import TABLE_Z, Cubes

Z = TABLE_Z


def line(a, b, frames):
    """Frames (frames, 3) from a to b (excluded a, included b)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a + (b - a) * (np.arange(1, frames + 1) / frames)[:, None]


def two_cube_plan(moves, start, frames_per_move=10):
    """A double-cube plan moving one cube at a time: moves = [(cube, target)], start (2, 3)."""
    pos, out = np.array(start, float), []
    for cube, target in moves:
        seg = np.repeat(pos[None], frames_per_move, axis=0)
        seg[:, cube] = line(pos[cube], target, frames_per_move)
        out.append(seg)
        pos = seg[-1].copy()
    return np.concatenate(out).reshape(-1, 6)


class Recorder:
    """A stand-in performer policy that keeps the goals it was given (features 28:31) and stays still."""

    def __init__(self):
        self.goals = []

    def act(self, state, generator):
        self.goals.append(state[28:].numpy().copy())
        return torch.zeros(5)


@pytest.fixture
def task():
    return Cubes("double")


START = np.array([[0.0, -1.0, Z], [0.0, 1.0, Z]])
GOAL = np.array([[1.0, 0.0, Z], [0.0, 1.0, Z]])


def test_a_one_cube_at_a_time_plan_reaching_the_goal_scores_above_half(task):
    plan = two_cube_plan([(0, GOAL[0])], START)
    assert task.violations(plan, START.ravel()) == []
    assert task.goal_step(plan, START.ravel(), GOAL.ravel()) is not None
    value = task.evaluate_plan(plan, START.ravel(), GOAL.ravel())
    assert 0.5 < value <= 1.0
    # progress only: cube 1 is already at its target, cube 0 is not moved
    still = np.repeat(START.reshape(1, 6), 20, axis=0)
    assert task.evaluate_plan(still, START.ravel(), GOAL.ravel()) == pytest.approx(0.25)


def test_each_rule_of_the_appendix_zeroes_the_plan(task):
    s = START.ravel()
    both = np.concatenate([line(START[0], GOAL[0], 3), line(START[1], [0.0, 2.0, Z], 3)], axis=1)  # > moving_step
    assert "simultaneous movement" in task.violations(both, s)
    floating = two_cube_plan([(0, [1.0, 0.0, Z + 0.5])], START)
    assert task.violations(floating, s) == ["floating cube"]
    clash = two_cube_plan([(0, [0.1, 1.0, Z])], START)
    assert "collision" in task.violations(clash, s)
    stacked = two_cube_plan([(0, [0.0, 1.0, Z + 0.4])], START)   # a cube on top of another is fine
    assert task.violations(stacked, s) == []
    tower = np.array([[0.0, 1.0, Z + 0.4], [0.0, 1.0, Z]])        # cube 0 on cube 1
    covered = two_cube_plan([(0, [0.0, 1.2, Z + 0.4]), (1, [1.0, -1.0, Z])], tower, 10)
    assert "moves a covered cube" in task.violations(covered, tower.ravel())
    jump = two_cube_plan([(0, [2.0, 0.5, Z])], START, frames_per_move=1)      # 2.5 units in one frame
    assert task.violations(jump, s) == ["warp"]
    for plan in (both, floating, clash, covered, jump):
        start = tower.ravel() if plan is covered else s
        assert task.evaluate_plan(plan, start, GOAL.ravel()) == 0.0


def test_a_slide_rule_zeroes_a_plan_that_pushes_a_resting_cube_across_and_keeps_a_carry():
    s = START.ravel()
    hop = two_cube_plan([(0, [0.6, -1.0, Z])], START, frames_per_move=1)        # 0.6 along the table
    carry = np.concatenate([two_cube_plan([(0, [0.0, -1.0, 1.5])], START, 3),     # up, across, down
                            two_cube_plan([(0, [0.6, -1.0, 1.5]), (0, [0.6, -1.0, Z])],
                                          [[0.0, -1.0, 1.5], START[1]], 3)])
    creep = two_cube_plan([(0, [0.6, -1.0, Z])], START, frames_per_move=10)     # 0.06 a frame: rests jitter
    assert Cubes("double").violations(hop, s) == []                               # the appendix's rules allow it
    strict = Cubes("double", slide_step=0.3)
    assert strict.violations(hop, s) == ["slide"] and strict.evaluate_plan(hop, s, GOAL.ravel()) == 0.0
    assert strict.violations(carry, s) == [] and strict.violations(creep, s) == []
    assert Cubes("double").with_evaluator(slide_step=0.3).violations(hop, s) == ["slide"]


def test_object_wise_guidance_acts_on_the_focused_cube_alone(task):
    x0 = torch.randn(2, 8, 6, requires_grad=True)
    start, goal = torch.zeros(2, 6), torch.ones(2, 6)
    j = task.guidance_objective(x0, start, goal, focus=torch.tensor([0, 1]))
    (g,) = torch.autograd.grad(j.sum(), x0)
    assert g[0, :, 3:].abs().max() == 0 and g[0, :, :3].abs().max() > 0
    assert g[1, :, :3].abs().max() == 0 and g[1, :, 3:].abs().max() > 0
    holistic = task.guidance_objective(x0, start, goal)
    per_cube = [task.guidance_objective(x0, start, goal, focus=torch.tensor([c, c])) for c in (0, 1)]
    assert torch.allclose(holistic, (per_cube[0] + per_cube[1]) / 2)


def test_plan_moves_cuts_a_plan_into_one_cube_runs_in_order():
    plan = two_cube_plan([(1, [1.0, 1.0, Z]), (0, [0.0, 0.0, Z])], START)
    moves = plan_moves(plan, START.ravel(), 2, moving_step=0.05, min_travel=0.3)
    assert [m[0] for m in moves] == [1, 0]
    assert moves[0][1] == 0 and moves[0][2] == 9 and moves[1][1] == 10 and moves[1][2] == 19
    noise = np.repeat(START.reshape(1, 6), 5, axis=0) + 0.01
    assert plan_moves(noise, START.ravel(), 2, moving_step=0.05, min_travel=0.3) == []


def test_performer_inputs_are_the_arm_one_cube_and_its_goal():
    obs = np.arange(37, dtype=np.float32)
    f = features(obs, 1, np.array([7.0, 8.0, 9.0]))
    assert f.shape == (FEATURE_DIM,) and FEATURE_DIM == 31
    assert np.array_equal(f[:19], obs[:19]) and np.array_equal(f[19:28], obs[28:37]) and list(f[28:]) == [7, 8, 9]
    batch = features(np.stack([obs, obs]), np.array([0, 1]), np.zeros((2, 3)))
    assert np.array_equal(batch[0, 19:28], obs[19:28]) and np.array_equal(batch[1, 19:28], obs[28:37])


def test_relabelled_goals_follow_the_cube_that_moves():
    obs = np.zeros((1, 60, 37), np.float32)
    obs[0, :, 28] = np.linspace(0, 5, 60)          # cube 1 slides along x; cube 0 stays
    data = GoalTransitions(obs, np.zeros((1, 60, 5), np.float32))
    b = data.sample(np.random.default_rng(0), 64)
    goal_x = b["state"][:, 28]                      # features: arm 0:19, the moved cube 19:28, goal 28:31
    cube_x = b["state"][:, 19]
    assert (b["state"][:, 19] == 0).mean() < 0.5    # the sliding cube is the one chosen
    assert (goal_x >= cube_x - 1e-6).all()          # goals lie ahead on the slide
    assert ((b["done"] == 1) == (np.abs(b["next_state"][:, 19] - goal_x) < 0.1)).all()
    assert (b["reward"] <= 0).all() and (b["reward"] > -1).all()


def test_mctd_object_wise_meta_actions_are_cubes_times_scales(task):
    from mctd.planners.mctd import MCTD

    class Stub:
        plan_tokens, pyramid_slope, partial_denoising_steps = 4, 1, 20

        class schedule:
            sampling_steps = 20

    planner = MCTD(Stub(), guidance_scales=(1.0, 2.0, 4.0), object_wise=True)
    acts = planner.meta_actions(task)
    assert len(acts) == 6 and acts[:3] == [(0, 1.0, 0), (0, 2.0, 0), (0, 4.0, 0)] and acts[3][0] == 1
    assert planner.meta_actions(task, (1,)) == [(1, 1.0, 1), (1, 2.0, 1), (1, 4.0, 1)]   # a deadlock's
    with pytest.raises(ConfigError, match="no objects|has none"):
        planner.meta_actions(get_task("pointmaze-medium"))
    assert len(MCTD(Stub(), guidance_scales=(1.0, 2.0, 4.0)).meta_actions(task)) == 3


def test_cube_recipes_and_bad_input():
    assert cube_data.recipe("quadruple")["episodes"] == 5000
    assert cube_data.recipe("triple", "cpu")["episodes"] == 600
    assert cube_data.recipe("double", split="val")["episodes"] == 100
    with pytest.raises(ConfigError, match="unknown cube count 'quintuple'.*single"):
        cube_data.recipe("quintuple")
    with pytest.raises(ConfigError, match="unknown dataset size 'huge'.*cpu"):
        cube_data.recipe("single", "huge")
    with pytest.raises(ConfigError, match="unknown task 'cube-quintuple'"):
        get_task("cube-quintuple")
    t = get_task("cube-triple")
    assert (t.state_dim, t.horizon, t.episode_steps, t.guidance_objects) == (9, 500, 1000, 3)
    dense = get_task("cube-single", frame_stride=1)
    assert dense.warp_threshold == pytest.approx(0.4) and get_task("cube-single").warp_threshold == pytest.approx(2.0)


@pytest.fixture(scope="module")
def tiny_cubes(data_root):
    rec = cube_data.recipe("double", episodes=3, episode_length=60, seed=2)
    path = cube_data.generate(rec, data_root, chunk_episodes=2, progress=False)
    return rec, path


def test_play_data_has_ogbench_layout_and_a_resumed_run_equals_an_uninterrupted_one(tiny_cubes, tmp_path):
    rec, path = tiny_cubes
    d = cube_data.load(path, rec)
    assert d["observations"].shape == (3, 60, 37) and d["actions"].shape == (3, 60, 5)
    assert d["qpos"].shape[-1] == 28 and np.abs(d["actions"]).max() <= 1.0
    z = cube_data.cube_positions(d["observations"], "double")[..., 2]
    assert abs(float(np.median(z)) - TABLE_Z) < 0.05            # cubes rest on the table most of the time
    root = tmp_path / "killed"
    final = cube_data.dataset_path(rec, root)
    parts = final.with_suffix(".parts")
    cube_data.generate(rec, root, chunk_episodes=2, progress=False)
    kept = np.load(final)["observations"]
    final.unlink()                                                # as if killed after chunk 0 of 2
    parts.mkdir()
    first = cube_data.generate(dict(rec, episodes=2), tmp_path / "one", chunk_episodes=2, progress=False)
    with np.load(first) as f:
        np.savez(parts / "00000.npz", **{k: f[k] for k in cube_data.KEYS})
    resumed = cube_data.load(cube_data.generate(rec, root, chunk_episodes=2, progress=False), rec)
    assert np.array_equal(resumed["observations"], kept)


def test_a_cut_short_cube_dataset_is_refused(tiny_cubes, tmp_path):
    rec, path = tiny_cubes
    bad = tmp_path / "cut.npz"
    bad.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(ConfigError, match="truncated"):
        cube_data.load(bad, rec)
    with pytest.raises(ConfigError, match=r"expected \(episodes, length, 46\)"):
        cube_data.load(path, dict(rec, cubes="triple"))


def test_cube_plan_windows_hold_cube_positions(tiny_cubes, data_root):
    rec, _ = tiny_cubes
    task = get_task("cube-double", frame_stride=5, horizon=40)
    windows = cube_data.plan_dataset(task, episodes=3, seed=2, root=data_root, episode_length=60)
    batch = windows.sample(np.random.default_rng(0), 4)
    assert batch.shape == (4, 1 + 8, 6)
    # window 0: episode 0's cube positions (2 cubes x 3) at steps 0, 5, ..., 40, normalised
    positions = cube_data.cube_positions(cube_data.load(cube_data.dataset_path(rec, data_root), rec)["observations"],
                                         "double")
    np.testing.assert_allclose(windows.batch(np.array([0]))[0] * windows.std + windows.mean, positions[0, 0:41:5],
                               atol=1e-5)
    with pytest.raises(ConfigError, match="unknown dataset size"):
        get_dataset("pointmaze-medium", size="tiny")


def test_performer_training_resumes_exactly_and_its_checkpoint_is_checked(data_root, tmp_path, small_ckpt):
    from mctd.performer.training import load_performer, train_performer

    kw = dict(episodes=2, episode_length=80, progress=False)
    train_performer("small", "single", tmp_path / "straight", data_root, **kw)
    train_performer("small", "single", tmp_path / "killed", data_root, max_steps=20, **kw)
    cfg = train_performer("small", "single", tmp_path / "killed", data_root, **kw)
    assert cfg["step"] == 40
    a, _ = load_performer(tmp_path / "straight")
    b, config = load_performer(tmp_path / "killed")
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    assert config["kind"] == "cube performer" and config["data"]["cubes"] == "single"
    state = torch.zeros(31)
    action = b.act(state, torch.Generator().manual_seed(0))
    assert action.shape == (5,) and action.abs().max() <= 1
    with pytest.raises(ConfigError, match="is not a cube performer checkpoint"):
        load_performer(small_ckpt)                                 # a planner's denoiser
    with pytest.raises(ConfigError, match="another performer or dataset"):
        train_performer("small", "double", tmp_path / "killed", data_root, **kw)
    with pytest.raises(ConfigError, match="unknown performer recipe 'big'"):
        train_performer("big", "single", tmp_path / "x", data_root, **kw)


def test_performer_prepositions_follows_the_plan_two_frames_ahead_then_drops():
    from mctd.performer.cube_task import CubePerformer

    policy = Recorder()
    perf = CubePerformer(policy, 1, preposition_steps=3, drop_steps=2, moving_step=0.05)
    start = np.array([0.0, 0.0, Z])
    plan = line(start, [2.0, 0.0, Z], 10)                      # cube 0 slides 2 units over 10 frames
    obs = np.zeros(28)
    obs[12:15] = [0.0, 0.0, 2.0]                               # effector high above the cube
    obs[19:22] = start
    a = perf.act(obs, plan, 0)
    assert perf._phase == "preposition" and a[2] < 0 and a[4] == -1.0   # down towards the hover point, open
    for t in range(1, 4):
        perf.act(obs, plan, t)
    assert perf._phase == "follow" and np.allclose(policy.goals[-1], plan[2])   # two frames ahead
    obs[19:22] = plan[5]                                      # the cube has moved along the plan
    perf.act(obs, plan, 5)
    assert policy.goals[-1][0] > plan[5][0]                   # its goal moved on ahead of it
    obs[19:22] = plan[-1]                                     # the cube is at the move's end
    a = perf.act(obs, plan, 6)
    assert perf._phase == "finish" and list(a) == [0.0, 0.0, 1.0, 0.0, -1.0]   # lift and open


def test_a_plan_whose_first_move_is_already_done_hands_on_to_the_next_at_its_first_step():
    from mctd.performer.cube_task import CubePerformer

    held, other = np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, Z])
    start = np.stack([held + [0.35, 0.0, 0.0], other])          # the plan starts 0.35 beside the held cube
    plan = np.concatenate([np.repeat(start[None], 3, axis=0),
                           np.stack([np.repeat(start[0][None], 6, axis=0), line(other, [2.0, 1.0, Z], 6)], axis=1)])
    obs = np.zeros(37)
    obs[12:15], obs[17] = held, 1.0                              # the gripper holds cube 0
    obs[19:22], obs[28:31] = held, other
    perf = CubePerformer(Recorder(), 2, done_radius=0.5, moving_step=0.1)
    a = perf.act(obs, plan.reshape(len(plan), 6), 0)             # move 0 done at once: drop, then cube 1
    assert perf._move == 1 and perf._phase == "drop" and list(a) == [0.0, 0.0, 1.0, 0.0, -1.0]


def test_a_subgoal_distance_skips_plan_points_where_the_cube_already_is():
    from mctd.performer.cube_task import CubePerformer

    start = np.array([0.0, 0.0, Z])
    creep = line(start, [0.6, 0.0, Z], 6)                     # 0.1 units per frame, then faster
    plan = np.concatenate([creep, line(creep[-1], [2.0, 0.0, Z], 4)])
    obs = np.zeros(28)
    obs[12:15], obs[19:22] = start + [0.0, 0.0, 0.5], start    # pre-positioned above the cube
    for distance, goal in ((0.0, plan[2]), (0.45, plan[4])):
        policy = Recorder()
        perf = CubePerformer(policy, 1, preposition_steps=0, moving_step=0.05, subgoal_distance=distance)
        perf.act(obs, plan, 0)
        perf.act(obs, plan, 1)
        assert np.allclose(policy.goals[-1], goal)


def test_carry_slides_lifts_a_sliding_move_and_leaves_a_carried_one_and_the_other_cubes():
    from mctd.performer.cube_task import carried

    start = np.array([[0.0, 0.0, Z], [1.0, 1.0, Z]])
    slide = line(start[0], [0.6, 0.0, Z], 2)                            # cube 0 hops 0.6 along the table
    lifted = np.concatenate([line([0.6, 0.0, Z], [0.6, 0.0, 1.2], 3), line([0.6, 0.0, 1.2], [-1.0, 0.0, Z], 4)])
    plan = np.concatenate([np.repeat(start[None], 2, axis=0),
                           np.stack([slide, np.repeat(start[1][None], 2, axis=0)], axis=1),
                           np.stack([lifted, np.repeat(start[1][None], 7, axis=0)], axis=1)])   # (11, 2, 3)
    points, moves = carried(plan, [(0, 2, 3), (0, 4, 10)], lift=1.0, step=0.25)
    cube, lo, hi = moves[0]
    arc = points[lo:hi + 1, 0]
    assert cube == 0 and np.allclose(arc[0], plan[2, 0]) and np.allclose(arc[-1], plan[3, 0])
    assert np.isclose(arc[:, 2].max(), Z + 1.0)                          # lifted 1 unit above its ends
    assert np.all(np.linalg.norm(np.diff(arc, axis=0), axis=-1) <= 0.25 + 1e-9)
    assert np.allclose(points[lo:hi + 1, 1], start[1])                   # the other cube stays put
    assert moves[1] == (0, hi + 1, hi + 7) and np.allclose(points[hi + 1:], plan[4:])   # carried: kept
    assert np.allclose(points[:lo], plan[:2])


def test_a_performer_setting_on_a_maze_is_refused(small_ckpt, tmp_path):
    from mctd.eval.store import EpisodeStore
    from mctd.eval.sweep import run_sweep

    with pytest.raises(ConfigError, match="performer setting is for cube tasks"):
        run_sweep(EpisodeStore(tmp_path / "e.jsonl"), "small", ["pointmaze-medium"], [], [1], [0],
                  checkpoints_root=small_ckpt.parent.parent, progress=False,
                  variants=[("MCTD", "mctd", {"performer": "single", "max_search": 2})])


def test_a_cube_put_down_and_picked_up_again_makes_two_moves():
    put_down = two_cube_plan([(1, [1.0, 1.0, Z])], START)
    rest = np.repeat(put_down[-1:], 5, axis=0)                     # 5 still frames
    again = two_cube_plan([(1, [1.5, 1.0, 1.0]), (1, [2.0, 1.0, Z])], put_down[-1].reshape(2, 3), 5)  # lifted
    plan = np.concatenate([put_down, rest, again])
    moves = plan_moves(plan, START.ravel(), 2, moving_step=0.05, min_travel=0.3)
    assert [(m[0], m[1]) for m in moves] == [(1, 0), (1, 15)]
    short_rest = np.concatenate([put_down, rest[:2], again])       # a pause of 2 frames does not split it
    assert len(plan_moves(short_rest, START.ravel(), 2, moving_step=0.05, min_travel=0.3)) == 1
    lift = two_cube_plan([(1, [0.5, 1.0, 1.2])], START)            # a pause in the air (a held cube) does not,
    hover = np.repeat(lift[-1:], 5, axis=0)
    carry = two_cube_plan([(1, [2.0, 1.0, Z])], lift[-1].reshape(2, 3))
    assert plan_moves(np.concatenate([lift, hover, carry]), START.ravel(), 2, moving_step=0.05,
                      min_travel=0.3) == [(1, 0, 24)]
    slide = np.concatenate([put_down, rest, two_cube_plan([(1, [2.0, 1.0, Z])], put_down[-1].reshape(2, 3))])
    assert plan_moves(slide, START.ravel(), 2, moving_step=0.05, min_travel=0.3) == [(1, 0, 24)]  # nor a slide


def test_an_object_plan_moves_its_cube_alone_and_completes_its_move(task):
    jitter = two_cube_plan([(0, GOAL[0])], START, frames_per_move=4)   # 0.35 units per frame
    jitter[:, 3:] += 0.25 * np.sin(np.arange(len(jitter)))[:, None]      # cube 1 wobbles (token seams)
    assert "simultaneous movement" in task.violations(jitter, START.reshape(-1))
    held = task.object_plan(jitter, START.reshape(-1), 0)
    assert np.array_equal(held[:, :3], jitter[:, :3]) and np.allclose(held[:, 3:], START[1])
    assert task.violations(held, START.reshape(-1)) == []
    assert task.object_goal_step(held, START.reshape(-1), GOAL.reshape(-1), 0) == len(held) - 1
    # cube 1 starts at its target: holding it there completes no move; nor does a rule-breaking plan
    assert task.object_goal_step(task.object_plan(jitter, START.reshape(-1), 1), START.reshape(-1),
                                 GOAL.reshape(-1), 1) is None
    assert task.object_goal_step(jitter, START.reshape(-1), GOAL.reshape(-1), 0) is None
    with pytest.raises(NotImplementedError, match="no objects"):
        get_task("pointmaze-medium").object_plan(jitter[:, :2], np.zeros(2), 0)


def test_mctd_holding_others_plans_each_node_with_its_own_cube_moving():
    from mctd.diffusion.model import PlanDenoiser
    from mctd.diffusion.schedule import NoiseSchedule
    from mctd.planners.mctd import MCTD
    from mctd.planners.registry import default_params
    from tests.test_diffusion import PosteriorMean

    sched = NoiseSchedule("linear", 1000, 10)
    model = PlanDenoiser(net=PosteriorMean(sched), schedule=sched, frame_stack=2, frame_stride=5, horizon=40,
                         mean=torch.zeros(6), std=torch.ones(6))
    task = Cubes("double", horizon=40)
    planner = MCTD(model, guidance_scales=(1.0, 2.0), object_wise=True, hold_others=True, max_search=12,
                   partial_denoising_steps=4, early_stop=False)
    out = planner._plan(task, torch.tensor(START.reshape(1, -1), dtype=torch.float32),
                        torch.tensor(GOAL.reshape(1, -1), dtype=torch.float32), torch.Generator().manual_seed(0), 0)
    nodes = [n for n in out["tree"].nodes() if n.simulated is not None]
    assert len(nodes) == 12
    for n in nodes:
        moving = planner.actions[n.action][0]
        held = task.positions(n.simulated)[:, 1 - moving]
        assert np.allclose(held, START[1 - moving], atol=1e-6)
    assert {planner.actions[n.action][0] for n in nodes} == {0, 1}
    with pytest.raises(ConfigError, match="hold_others needs object_wise"):
        MCTD(model, hold_others=True)
    assert default_params("mctd", task)["hold_others"] and not default_params("mctd", Cubes("single"))["hold_others"]


SWAP = np.array([[0.0, -1.0, Z], [0.0, 1.0, Z]])   # each cube sits on the other's target (double task 4)


def test_legal_moves_go_to_free_targets_and_in_a_swap_to_temporary_places(task):
    gen = torch.Generator().manual_seed(0)
    places = task.legal_moves(SWAP.ravel(), SWAP[::-1].ravel(), gen)
    assert [j for j, _ in places] == [0, 1] and not task.placeable(SWAP.ravel(), SWAP[::-1].ravel()).any()
    spots = [task.positions(g)[j] for j, g in places]
    for (j, g), spot in zip(places, spots):
        assert np.allclose(task.positions(g)[1 - j], SWAP[j])            # the other cube's real target
        assert spot[2] == Z and np.abs(spot[:2]).max() <= task.temporary_range
        assert np.linalg.norm(SWAP - spot, axis=-1).min() >= task.temporary_clearance
    assert np.linalg.norm(spots[0] - spots[1]) >= task.temporary_clearance
    # once cube 0 is out of the way, cube 1's target is free: its move is the only one, and nothing is drawn
    aside = np.array([spots[0], SWAP[1]])
    state = gen.get_state()
    moves = task.legal_moves(aside.ravel(), SWAP[::-1].ravel(), gen)
    assert [j for j, _ in moves] == [1] and np.array_equal(moves[0][1], SWAP[::-1].ravel())
    assert torch.equal(gen.get_state(), state) and task.placeable(aside.ravel(), SWAP[::-1].ravel()).tolist() == [0, 1]
    assert [j for j, _ in task.legal_moves(START.ravel(), GOAL.ravel(), gen)] == [0]   # cube 1 is at its target
    assert task.legal_moves(GOAL.ravel(), GOAL.ravel(), gen) == []
    # a tower of cube 1 on cube 0 at (0, 2): cube 0 goes first (cube 1 cannot float there); with cube 1
    # on the base's spot neither can, and cube 1 goes aside
    tower = np.array([[0.0, 2.0, Z], [0.0, 2.0, Z + 0.4]]).ravel()
    assert [j for j, _ in task.legal_moves(np.array([[1.0, 0.0, Z], [0.0, -2.0, Z]]).ravel(), tower, gen)] == [0]
    blocked = task.legal_moves(np.array([[1.0, 0.0, Z], [0.0, 2.0, Z]]).ravel(), tower, gen)
    assert [j for j, _ in blocked] == [1] and not np.allclose(task.positions(blocked[0][1])[1], [0.0, 2.0, Z + 0.4])
    # a covered cube cannot move: with cube 1 on top of cube 0, only cube 1's move is legal
    stack = np.array([[1.0, 0.0, Z], [1.0, 0.0, Z + 0.4]]).ravel()
    assert [j for j, _ in task.legal_moves(stack, np.array([[-1.0, 0.0, Z], [0.0, -2.0, Z]]).ravel(), gen)] == [1]


def test_mctd_plans_a_swap_through_a_temporary_place():
    from mctd.diffusion.model import PlanDenoiser
    from mctd.diffusion.schedule import NoiseSchedule
    from mctd.planners.mctd import MCTD
    from mctd.planners.registry import default_params
    from tests.test_diffusion import PosteriorMean

    sched = NoiseSchedule("linear", 1000, 10)
    model = PlanDenoiser(net=PosteriorMean(sched), schedule=sched, frame_stack=2, frame_stride=5, horizon=40,
                         mean=torch.zeros(6), std=torch.ones(6))
    task = Cubes("double", horizon=40)
    planner = MCTD(model, guidance_scales=(1.0, 2.0), object_wise=True, hold_others=True, legal_moves=True,
                   max_search=40, partial_denoising_steps=4, early_stop=False)
    start, goal = (torch.tensor(x.reshape(1, -1), dtype=torch.float32) for x in (SWAP, SWAP[::-1]))
    out = planner._plan(task, start, goal, torch.Generator().manual_seed(0), 0)
    # neither target is free: every child takes a cube to its temporary place, scored against it
    assert [(obj, k) for obj, _, k in planner.actions] == [(0, 1), (0, 1), (1, 2), (1, 2)]
    places = task.legal_moves(SWAP.ravel(), SWAP[::-1].ravel(), torch.Generator().manual_seed(0))
    nodes = [n for n in out["tree"].nodes() if n.simulated is not None]
    assert len(nodes) == 40
    for n in nodes:
        obj, _, k = planner.actions[n.action]
        assert n.reward == task.evaluate_plan(n.simulated, SWAP.ravel(), places[k - 1][1])
        assert np.allclose(task.positions(n.simulated)[:, 1 - obj], SWAP[1 - obj], atol=1e-6)
    with pytest.raises(ConfigError, match="legal_moves needs hold_others"):
        MCTD(model, object_wise=True, legal_moves=True)
    assert default_params("mctd", task)["legal_moves"] and not default_params("mctd", Cubes("single"))["legal_moves"]


def test_the_performer_table_is_taken_as_committed_unless_measured(tmp_path):
    from mctd.eval.tables import write_table
    from mctd.sections.cubes import PERFORMER_FILES, performer_section

    committed = tmp_path / "figures"
    rows = [dict(task=f"cube-{c}", method="performer, subgoal 10 steps ahead", setting="s", metric="success",
                 mean=0.5, std=0.1, n=50, source="ours") for c in ("single", "double")]
    write_table(rows, committed, "performer_alone", percent=("success",))
    (committed / "performer_alone.json").write_text("[]")
    got = performer_section("cpu", ["double"], tmp_path / "run", measure=False, committed=committed)
    assert [r["task"] for r in got] == ["cube-double"] and got[0]["mean"] == 0.5
    assert all((tmp_path / "run" / name).read_bytes() == (committed / name).read_bytes() for name in PERFORMER_FILES)
