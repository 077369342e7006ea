"""The ant performer measured alone (issue 38): held-out subgoals, and the BFS oracle's corridor as a plan."""
import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.eval.ant_performer import OraclePlanner, data_step, oracle_trials, subgoal_trials
from mctd.tasks import antmaze_data, get_task
from mctd.tasks.maze_geometry import MazeGeometry


class Recorder:
    """A stand-in DQL policy: remembers each input and answers with a fixed action."""

    def __init__(self, action=0.0):
        self.inputs, self.action = [], action

    def act(self, state, generator=None):
        self.inputs.append(state.numpy().copy())
        return torch.full((8,), self.action)


def test_the_shortest_path_walks_cell_centres_spacing_apart_and_never_through_a_wall():
    maze = np.ones((5, 6), dtype=int)
    maze[1, 1:5] = 0
    maze[2:4, 4] = 0
    maze[3, 1:4] = 0                        # a U: (1,1)..(1,4) down (2,4),(3,4) back (3,3)..(3,1)
    g = MazeGeometry(maze)
    start, goal = g.ij_to_xy((1, 1)), g.ij_to_xy((3, 1))
    path = g.shortest_path(start, goal, spacing=1.5)
    np.testing.assert_allclose(path[0], start)
    np.testing.assert_allclose(path[-1], goal)
    assert np.linalg.norm(np.diff(path, axis=0), axis=-1).max() <= 1.5 + 1e-9
    assert not g.path_crosses_wall(path)
    length = np.linalg.norm(np.diff(path, axis=0), axis=-1).sum()
    assert length == pytest.approx(8 * g.unit)       # 8 cells along the U, not the 2 through its wall
    for corner in ((1, 4), (3, 4)):                   # it turns at the corner cells' centres
        assert np.linalg.norm(path - g.ij_to_xy(corner), axis=-1).min() < 1e-9
    np.testing.assert_allclose(g.shortest_path(start, start, 1.0), [start])   # already there: one point
    with pytest.raises(ValueError, match="spacing must be > 0"):
        g.shortest_path(start, goal, 0.0)


def test_subgoal_trials_ask_for_the_ants_own_later_position_and_stop_when_reached(data_root):
    rec = antmaze_data.recipe("medium", "stub", episodes=2, episode_length=40)
    data = antmaze_data.load(antmaze_data.generate(rec, lambda x: np.zeros(8), data_root, progress=False), rec)
    policy = Recorder()
    near = subgoal_trials(policy, "medium", data, ahead=10, trials=4, radius=1.0)
    assert near["success"] == 1.0 and near["median_steps"] == 1.0   # a still ant is already there
    assert near["median_start_distance"] < 1.0 and near["median_closest"] <= near["median_start_distance"] + 0.1
    goals = {tuple(np.round(x[29:31], 5)) for x in policy.inputs}
    later = {tuple(np.round(p, 5)) for p in data["observations"][:, 10:, :2].reshape(-1, 2)}
    assert goals <= later
    far = subgoal_trials(Recorder(), "medium", data, ahead=10, trials=3, budget=2, radius=1e-6)
    assert far["success"] == 0.0 and far["median_steps"] == 20.0     # budget x ahead steps, then given up
    assert data_step(data) < 0.1                                     # the still ant barely moves
    with pytest.raises(ConfigError, match="need episodes longer than the data's 40 steps"):
        subgoal_trials(Recorder(), "medium", data, ahead=40)
    fallen = dict(data, observations=data["observations"].copy())
    fallen["observations"][0, :, 2] = 0.25                            # episode 0's ant lies on its back
    policy = Recorder()
    subgoal_trials(policy, "medium", fallen, ahead=10, trials=6)
    upright = {tuple(np.round(p, 5)) for p in data["observations"][1, 10:, :2]}
    assert {tuple(np.round(x[29:31], 5)) for x in policy.inputs} <= upright   # subgoals from episode 1 only
    fallen["observations"][1, :, 2] = 0.25
    with pytest.raises(ConfigError, match="fallen over .* in every state"):
        subgoal_trials(Recorder(), "medium", fallen, ahead=10)


def test_oracle_trials_play_the_corridor_as_a_plan_with_the_ant_performer(data_root):
    task = get_task("antmaze-medium", frame_stride=5)
    start, goal = task.task_start_goal(1)
    plan = OraclePlanner(task, spacing=0.7).plan(task, np.concatenate([start, np.zeros(27)]), goal, None).plan
    np.testing.assert_allclose(plan[-1], goal)
    assert not task.geometry.path_crosses_wall(np.concatenate([start[None], plan]))
    assert np.linalg.norm(np.diff(plan, axis=0), axis=-1).max() <= 0.7 + 1e-9
    rec = antmaze_data.recipe("medium", "stub", episodes=2, episode_length=40)
    data = antmaze_data.load(antmaze_data.generate(rec, lambda x: np.zeros(8), data_root, progress=False), rec)
    policy = Recorder()
    rows = oracle_trials(policy, "medium", data, frame_stride=5, task_ids=(1,))
    assert rows == [dict(task_id=1, seed=0, success=False, steps=1000, fallen=False)]   # a still policy never arrives
    assert len(policy.inputs) == 1000
    first_goal = policy.inputs[0][29:31]
    assert np.linalg.norm(first_goal - start) > 0 and not task.geometry.in_wall(first_goal[None])[0]


def test_the_performer_report_measures_a_trained_performer_on_its_own_experts_data(tmp_path, data_root, capsys):
    from pathlib import Path

    from mctd.__main__ import main
    from mctd.expert.evaluation import expert_policy
    from mctd.eval.ant_performer import performer_report
    from mctd.performer.training import train_ant_performer

    expert_dir = Path(__file__).resolve().parents[1] / "checkpoints" / "ant_expert"
    expert = expert_policy(expert_dir)
    out = tmp_path / "performer"
    train_ant_performer("small", "medium", expert, out, data_root, episodes=10, episode_length=60, progress=False)
    report = performer_report(out, expert, data_root, trials=2, seeds=1)
    assert report["validation"]["split"] == "val" and report["validation"]["episodes"] == 1
    assert [s["ahead"] for s in report["subgoals"]] == [10, 50] and all(s["trials"] == 2 for s in report["subgoals"])
    assert [r["task_id"] for r in report["oracle"]["episodes"]] == [1, 2, 3, 4, 5]
    assert report["oracle"]["success"] == np.mean([r["success"] for r in report["oracle"]["episodes"]])
    with pytest.raises(ConfigError, match="learnt from the data of expert"):
        performer_report(out, (expert[0], "another"), data_root)
    assert main(["performer", "--cubes", "single", "--out", str(out), "--evaluate"]) == 2
    assert "--evaluate measures an ant performer" in capsys.readouterr().err
