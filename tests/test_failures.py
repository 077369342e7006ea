"""Failed episodes are classified from their plan and rollout; the walls only measure."""
import numpy as np
import pytest

from mctd.eval.failures import FAILURE_CLASSES, NO_GOAL_SPLIT, classify_failure, failure_counts, top_frame_step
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
    assert c["warp_frame"] is None and not c["goal_past_warp"] and not c["warp_at_start"]


def test_a_plan_that_reaches_the_goal_only_past_a_warp_is_split_out_of_no_goal_plan(corridor):
    task, start, goal = corridor
    off = start + [0.0, 1.5 * task.warp_threshold]             # frame 0 a warp away from the start
    c = classify_failure(task, line(off, goal, 30), start, goal, line(start, off, 30))
    assert c["failure"] == "no_goal_plan" and c["goal_frame"] is None    # the evaluator's value is 0
    assert c["goal_past_warp"] and c["warp_at_start"] and c["warp_frame"] == 0
    steps = line(start, goal, 30)                              # a mid-plan jump ahead (frame 6), then on
    jumped = np.concatenate([steps[:6], steps[20:]])
    assert task.first_warp(jumped, start) == 6 and task.first_warp(steps, start) is None
    c = classify_failure(task, jumped, start, goal, jumped)
    assert c["failure"] == "no_goal_plan" and c["warp_frame"] == 6 and c["goal_past_warp"] and not c["warp_at_start"]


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
    classes = [r for r in rows if r["metric"] in FAILURE_CLASSES]
    assert all(r["n"] == len(failed) for r in classes)
    assert sum(r["mean"] for r in classes) == pytest.approx(1.0)  # every reproduced failure in exactly one class
    no_goal = [k for k in kept.values() if k["failure"] == "no_goal_plan" and not k.get("inferred")]
    split = {r["metric"]: r for r in rows if r["metric"] in NO_GOAL_SPLIT}  # shares within the re-run no_goal_plan
    assert set(split) == (set(NO_GOAL_SPLIT) if no_goal else set())
    assert all(r["n"] == len(no_goal) for r in split.values())
    if no_goal:
        assert split["goal_past_warp"]["mean"] == pytest.approx(np.mean([k["goal_past_warp"] for k in no_goal]))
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
    assert {r["method"] for r in rows} == {"Diffusion Forcing"}
    assert sum(r["mean"] for r in rows if r["metric"] in FAILURE_CLASSES) == pytest.approx(1.0)


def test_a_no_goal_plan_kept_before_the_split_is_classified_again_in_its_place(small_ckpt, tmp_path):
    import json

    from mctd.eval.store import EpisodeStore
    from mctd.eval.sweep import run_sweep
    from mctd.sections.maze_failures import FAILURES, failure_section

    root, columns = small_ckpt.parent.parent, [("Diffusion Forcing", "diffusion_forcing", {})]
    records = run_sweep(EpisodeStore(tmp_path / "episodes.jsonl"), "small", ["pointmaze-medium"], [], [1, 2], [0],
                        checkpoints_root=root, progress=False, variants=columns)
    args = ("small", ["medium"], [1, 2], [0], tmp_path, None, root, columns)
    first = failure_section(*args, table="baseline_failures")
    path = tmp_path / FAILURES
    kept = EpisodeStore(path).records
    old = [k for k in kept.values() if k["failure"] == "no_goal_plan"]
    assert old, "the tiny model is expected to leave no_goal_plan failures"
    path.write_text("".join(json.dumps({f: v for f, v in k.items() if f not in ("warp_frame", *NO_GOAL_SPLIT)}) + "\n"
                            for k in kept.values()))          # as kept before the split existed
    unsplit = failure_section(*args, run_missing=False, table="baseline_failures")
    assert not [r for r in unsplit if r["metric"] in NO_GOAL_SPLIT]            # nothing to split yet
    assert [r for r in unsplit if r["metric"] in FAILURE_CLASSES] == [r for r in first if r["metric"] in FAILURE_CLASSES]
    again = failure_section(*args, table="baseline_failures")                  # re-run, superseding
    assert again == first
    lines = path.read_text().splitlines()
    assert len(lines) == len(kept) + len(old) and len(EpisodeStore(path).records) == len(kept)
    assert all("goal_past_warp" in EpisodeStore(path).records[k["key"]] for k in old)
    assert failure_section(*args, table="baseline_failures") == first     # split now: nothing re-runs
    assert len(path.read_text().splitlines()) == len(lines)
    assert len([r for r in records if not r["success"]]) == len(kept)
