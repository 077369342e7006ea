"""Failed episodes are classified from their plan and rollout; the walls only measure."""
import numpy as np
import pytest

from mctd.eval.failures import FAILURE_CLASSES, classify_failure, failure_counts, top_frame_step
from mctd.tasks import get_task


@pytest.fixture(scope="module")
def corridor():
    """A sparse-plan medium-maze task and two horizontally adjacent free cells (a straight corridor)."""
    task = get_task("pointmaze-medium", frame_stride=5)
    g = task.geometry
    free = set(g.free_cells())
    i, j = next((i, j) for i, j in sorted(free) if (i, j + 1) in free and (i, j + 2) in free)
    return task, g.ij_to_xy((i, j)), g.ij_to_xy((i, j + 2))


def line(a, b, n):
    return np.linspace(a, b, n)


def test_a_plan_that_never_reaches_the_goal_is_no_goal_plan(corridor):
    task, start, goal = corridor
    plan = line(start, start + [0.5, 0.0], 20)                 # stays near the start
    c = classify_failure(task, plan, start, goal, plan)
    assert c["failure"] == "no_goal_plan" and c["goal_frame"] is None


def test_a_plan_through_a_wall_is_a_wall_crossing(corridor):
    task, start, goal = corridor
    g = task.geometry
    wall = next(c for c in np.ndindex(*g.maze_map.shape) if g.maze_map[c] == 1
                and 0 < c[0] < g.maze_map.shape[0] - 1)         # an inner wall block
    through = g.ij_to_xy(wall)
    plan = np.concatenate([line(start, through, 30), line(through, goal, 30)[1:]])
    c = classify_failure(task, plan, start, goal, plan)
    assert c["failure"] == "wall_crossing" and c["wall_depth"] >= 2.0  # through a block's centre: half a cell deep
    assert g.maze_map[tuple(c["wall_cell"])] == 1


def test_a_free_plan_faster_than_the_point_can_move_is_too_fast(corridor):
    task, start, goal = corridor
    step = 1.8                                                 # under the warp threshold (2.0), over 1.41
    assert step < task.warp_threshold and step > top_frame_step(5)
    plan = start + np.arange(1, 6)[:, None] * [step, 0.0]     # 9 units along the corridor in 5 frames
    c = classify_failure(task, plan, start, plan[-1], plan)
    assert c["failure"] == "too_fast" and c["top_step"] == pytest.approx(step)


def test_a_feasible_plan_the_controller_strays_from_is_a_controller_failure(corridor):
    task, start, goal = corridor
    plan = line(start, goal, 20)
    rollout = np.concatenate([line(start, start + [0.0, 1.5], 10), line(start + [0.0, 1.5], start + [1.0, 1.5], 10)])
    c = classify_failure(task, plan, start, goal, rollout)
    assert c["failure"] == "controller" and c["stray"] == pytest.approx(1.5) and c["stray_step"] >= 9
    assert failure_counts([c, c, {"failure": "too_fast"}]) == dict(zip(FAILURE_CLASSES, (0, 0, 1, 2)))


def test_failure_section_reruns_each_failed_episode_once_and_tabulates_from_what_it_kept(small_ckpt, tmp_path):
    from mctd.eval.store import EpisodeStore
    from mctd.eval.sweep import run_sweep
    from mctd.sections.maze_failures import FAILURES, failure_section

    root, overrides = small_ckpt.parent.parent, {"mctd": {"max_search": 3}}
    store = EpisodeStore(tmp_path / "episodes.jsonl")
    records = run_sweep(store, "small", ["pointmaze-medium"], ["mctd"], [1, 2], [0], overrides, root, progress=False)
    failed = [r for r in records if not r["success"]]
    assert failed, "the tiny model is expected to fail these episodes"
    args = ("small", ["medium"], [1, 2], [0], tmp_path, overrides, root, [("MCTD", "mctd", overrides["mctd"])])
    rows = failure_section(*args, run_missing=False)          # nothing classified yet, nothing re-run
    assert rows == [] and not EpisodeStore(tmp_path / FAILURES).records
    rows = failure_section(*args)
    kept = EpisodeStore(tmp_path / FAILURES).records
    assert sorted(kept) == sorted(r["key"] for r in failed) and all(k["reproduced"] for k in kept.values())
    assert {r["metric"] for r in rows} <= set(FAILURE_CLASSES) and all(r["n"] == len(failed) for r in rows)
    assert sum(r["mean"] for r in rows) == pytest.approx(1.0)  # every reproduced failure in exactly one class
    again = failure_section(*args, run_missing=False)           # from the kept classifications alone
    assert again == rows


def test_a_search_that_spent_its_whole_budget_under_the_simulation_stop_found_no_plan():
    from mctd.sections.maze_failures import exhausted_without_plan

    base = dict(success=0.0, searches=500, params=dict(max_search=500, stop_on="simulation", early_stop=True))
    assert exhausted_without_plan(base)
    assert not exhausted_without_plan(dict(base, searches=3))         # it stopped on a goal-reaching plan
    assert not exhausted_without_plan(dict(base, success=1.0))
    assert not exhausted_without_plan(dict(base, params=dict(base["params"], stop_on="terminal")))  # may still hold one
    assert not exhausted_without_plan(dict(base, params=dict(base["params"], early_stop=False)))


def test_the_baselines_failures_are_table_1s_diffuser_and_df_columns_in_their_own_table(small_ckpt, tmp_path):
    from mctd.eval.store import EpisodeStore
    from mctd.eval.sweep import run_sweep
    from mctd.sections.maze_failures import FAILURES, baseline_columns, failure_section

    assert [c[0] for c in baseline_columns()] == ["Diffuser", "Diffuser-Replanning", "Diffusion Forcing",
                                                  "Diffusion Forcing (tuned)"]
    root, columns = small_ckpt.parent.parent, [c for c in baseline_columns() if c[0] == "Diffusion Forcing"]
    records = run_sweep(EpisodeStore(tmp_path / "episodes.jsonl"), "small", ["pointmaze-medium"], [], [1, 2], [0],
                        checkpoints_root=root, progress=False, variants=columns)
    failed = [r for r in records if not r["success"]]
    assert failed, "the tiny model is expected to fail these episodes"
    rows = failure_section("small", ["medium"], [1, 2], [0], tmp_path, None, root, columns, table="baseline_failures")
    assert (tmp_path / "baseline_failures.csv").exists() and not (tmp_path / "mctd_failures.csv").exists()
    assert sorted(EpisodeStore(tmp_path / FAILURES).records) == sorted(r["key"] for r in failed)
    assert {r["method"] for r in rows} == {"Diffusion Forcing"} and sum(r["mean"] for r in rows) == pytest.approx(1.0)
