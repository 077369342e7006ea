import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.tasks import get_task


@pytest.fixture(scope="module")
def medium():
    return get_task("pointmaze-medium")


def test_geometry_matches_ogbench_layout(medium):
    g = medium.geometry
    assert g.maze_map.shape == (8, 8)
    start, goal = medium.task_start_goal(1)
    np.testing.assert_allclose(start, [0.0, 0.0])    # cell (1, 1)
    np.testing.assert_allclose(goal, [20.0, 20.0])   # cell (6, 6)
    assert not g.in_wall(start) and g.in_wall(np.array([8.0, 0.0]))  # cell (1, 3) is a wall
    assert g.path_crosses_wall(np.array([[0.0, 0.0], [12.0, 0.0]]))  # straight through (1, 3)
    assert not g.path_crosses_wall(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]))


def test_wall_touch_reports_first_segment_depth_and_cell(medium):
    g = medium.geometry  # row 1: free (1, 1), (1, 2); walls (1, 3), (1, 4); (2, 4) below (1, 4) is free
    np.testing.assert_allclose(g.wall_depth(np.array([[0.0, 0.0], [7.0, 0.0], [8.0, 0.5]])), [0.0, 1.0, 2.0])
    assert g.wall_touch(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])) is None
    # a corner cut half a unit into (1, 3) on the second segment, then back
    assert g.wall_touch(np.array([[0.0, 0.0], [4.0, 0.0], [6.5, 0.0], [4.0, 0.0]])) == \
        dict(segment=1, depth=0.5, cell=[1, 3])
    # straight through both walls: deepest 2.5 units in, at x = 8.5 (2.5 from (1, 2) and from (2, 4))
    touch = g.wall_touch(np.array([[0.0, 0.0], [12.0, 0.0]]))
    assert touch["segment"] == 0 and touch["cell"] == [1, 3] and touch["depth"] == pytest.approx(2.5)


def test_vertex_cells_exclude_straight_corridors(medium):
    g = medium.geometry
    # medium's five straight corridor cells (two opposite free neighbours, two walls); every other
    # free cell, junctions such as (3, 2) and dead ends such as (1, 1), is a vertex (goal) cell
    corridors = {(3, 3), (4, 5), (5, 1), (5, 6), (6, 2)}
    assert len(g.free_cells()) == 26
    assert set(map(tuple, g.vertex_cells())) == set(map(tuple, g.free_cells())) - corridors
    assert (3, 2) in set(map(tuple, g.vertex_cells())) and (1, 1) in set(map(tuple, g.vertex_cells()))


def test_evaluator_on_hand_made_plans(medium):
    start, goal = np.zeros(2), np.array([3.0, 0.0])
    line = np.stack([np.linspace(0.5, 5.0, 10), np.zeros(10)], axis=1)  # steps of 0.5
    t = medium.goal_step(line, start, goal)
    assert t == 2  # x = 1.5, the first frame within 2.0 of the goal
    assert medium.evaluate_plan(line, start, goal) == pytest.approx(0.8)  # (10 - 2) / 10
    warp = line.copy()
    warp[1:] += 5.0  # a jump of > 1.0 before the goal: no credit after it
    assert medium.evaluate_plan(warp, start, goal) == 0.0
    never = np.zeros((10, 2))
    assert medium.goal_step(never, start, np.array([20.0, 20.0])) is None
    assert medium.evaluate_plan(never, start, np.array([20.0, 20.0])) == 0.0


def test_plan_validity_checks_steps_start_jump_and_walls(medium):
    start = np.zeros(2)
    ok = np.stack([np.zeros(8), np.linspace(0.5, 4.0, 8)], axis=1)  # up into free cell (2, 1)
    assert medium.plan_is_valid(ok, start)
    assert not medium.plan_is_valid(ok + [0.0, 1.5], start)          # first step 2.0 from the start
    into_wall = np.stack([np.linspace(0.5, 8.0, 16), np.zeros(16)], axis=1)
    assert not medium.plan_is_valid(into_wall, start)


def test_sparse_task_uses_release_warp_threshold():
    assert get_task("pointmaze-medium").warp_threshold == 1.0
    assert get_task("pointmaze-medium", frame_stride=5).warp_threshold == 2.0


def test_guidance_objective_prefers_goal_reaching_plans(medium):
    start, goal = torch.zeros(1, 2), torch.ones(1, 2)
    at_goal = torch.cat([torch.zeros(1, 10, 2), torch.ones(1, 40, 2)], dim=1)
    at_start = torch.zeros(1, 50, 2)
    assert medium.guidance_objective(at_goal, start, goal) < medium.guidance_objective(at_start, start, goal)
    # Leaving the start with the first token is penalised 20x more than lagging later.
    late = at_goal.clone(); late[:, 10] = 0.0  # noqa: E702
    early = at_goal.clone(); early[:, 0] = 1.0  # noqa: E702
    assert medium.guidance_objective(early, start, goal) > medium.guidance_objective(late, start, goal)


def test_env_reset_is_noise_free_and_controller_reaches_a_near_point(medium):
    env = medium.make_env()
    obs, goal = medium.reset(env, 1, seed=3)
    np.testing.assert_allclose(obs[:2], [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(goal, [20.0, 20.0])
    assert obs.shape == (4,)
    plan = np.stack([np.zeros(10), np.linspace(0.2, 2.0, 10)], axis=1)
    for t in range(20):
        obs, _, _, _, info = env.step(medium.act(obs, plan, t))
    # The release's gains (kp 12.5 with the env's 0.2 step scale) overshoot: the point settles
    # into a small limit cycle around the held point, well inside the 1.0 success radius.
    np.testing.assert_allclose(obs[:2], plan[-1], atol=0.25)
    assert np.linalg.norm(obs[2:]) <= 0.2 * np.sqrt(2) + 1e-9  # velocity = last position change
    env.close()


def test_stitch_tasks_plan_shorter_than_their_episodes():
    from mctd.tasks.pointmaze import STITCH

    stitch, navigate = get_task("pointmaze-large-stitch"), get_task("pointmaze-large")
    assert stitch.name == "pointmaze-large-stitch" and stitch.dataset == "stitch"
    assert stitch.horizon == 100 < STITCH["episode_length"] and navigate.horizon == 500
    with pytest.raises(ConfigError, match="'pointmaze-tiny'.*pointmaze-medium-stitch"):
        get_task("pointmaze-tiny")


def test_sparse_controller_holds_each_waypoint_for_k_steps():
    task = get_task("pointmaze-medium", frame_stride=5)
    plan = np.array([[0.52, 0.0], [0.56, 0.0], [0.58, 0.03]])  # close: the PD action stays unclipped
    obs = np.array([0.5, 0.0, 0.0, 0.0])
    actions = np.array([task.act(obs, plan, t) for t in range(15)])
    for k in range(3):  # env steps 5k .. 5k + 4 all track waypoint k
        np.testing.assert_array_equal(actions[5 * k:5 * k + 5], np.repeat(actions[5 * k][None], 5, axis=0))
    assert not np.allclose(actions[4], actions[5]) and not np.allclose(actions[9], actions[10])
    np.testing.assert_allclose(actions[0], [0.25, 0.0])  # kp 12.5 x 0.02


def test_warp_locations_separate_start_token_boundary_and_inside_jumps():
    from mctd.eval.sample_quality import warp_locations

    steady = np.cumsum(np.full((6, 2), 0.5), axis=0)          # 6 frames, 3 tokens of 2, steps 0.71
    plans = np.stack([steady, steady.copy(), steady.copy(), steady.copy()])
    plans[1] += 5.0                                           # jumps at the start only
    plans[2, 2:] += 5.0                                       # jumps into frame 2: a token boundary
    plans[3, 3:] += 5.0                                       # jumps into frame 3: inside token 1
    out = warp_locations(plans, np.zeros((4, 2)), threshold=2.0, frame_stack=2)
    assert {k: v.tolist() for k, v in out.items()} == dict(start_warp=[0, 1, 0, 0], boundary_warp=[0, 0, 1, 0],
                                                          inside_warp=[0, 0, 0, 1])


def test_per_task_breakdown_averages_each_task_ids_samples():
    from mctd.eval.sample_quality import per_task, sample_task_ids

    ids = sample_task_ids(get_task("pointmaze-medium"), 7)
    assert ids.tolist() == [1, 2, 3, 4, 5, 1, 2]
    out = per_task(ids, dict(valid=[1, 0, 1, 0, 1, 0, 0], guided_reach=[True, True, False, False, True, True, True]))
    assert out["1"] == dict(samples=2, valid=0.5, guided_reach=1.0)
    assert out["2"] == dict(samples=2, valid=0.0, guided_reach=1.0)
    assert out["4"] == dict(samples=1, valid=0.0, guided_reach=0.0) and sorted(out) == ["1", "2", "3", "4", "5"]
