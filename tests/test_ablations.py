import numpy as np
import pytest
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError
from mctd.sections.ablations import META_ACTION_SETS, ONE_SHOT, ablation_variants, check_ablations, subplan_steps
from mctd.planners.greedy import GreedySearch
from mctd.planners.registry import default_params
from mctd.tasks import get_task
from tests.helpers import ScriptedTask


def test_subplan_count_maps_to_rows_per_expansion():
    from types import SimpleNamespace

    from mctd.planners.rows import SubplanRows

    # the cpu transformer: 50 sampling steps, 10 plan tokens -> last row 59
    cpu = SimpleNamespace(plan_tokens=10, schedule=SimpleNamespace(sampling_steps=50), pyramid_slope=1,
                          partial_denoising_steps=20)
    assert [subplan_steps(s, 59) for s in (1, 3, 5, 20)] == [59, 20, 12, 3]
    for s in (1, 3, 5, 20):  # the tree these rows build is S expansions deep
        rows = SubplanRows(cpu, partial_denoising_steps=subplan_steps(s, 59))
        assert rows.last_row == 59 and rows.max_depth == s


def test_ablation_tables_have_the_papers_columns():
    assert [v[0] for v in ablation_variants("greedy_search", 59)] == [
        "5 children", "10 children", "15 children", "20 children", "5 children, eta=1"]
    assert [v[2]["guidance_scales"] for v in ablation_variants("meta_action_sets", 59)] == list(META_ACTION_SETS.values())
    causal = ablation_variants("causal_denoising", 59)
    assert [(m, o.get("schedule", "pyramid")) for _, m, o in causal] == [
        ("diffusion_forcing", "full_sequence"), ("diffusion_forcing", "pyramid"), ("mctd", "full_sequence"), ("mctd", "pyramid")]
    assert ablation_variants("jumpiness", 59)[-1] == ("one-shot", "mctd", {"jumpy_interval": ONE_SHOT})
    # the base (Table 1's MCTD) stops on simulation at eta 0: those columns override nothing
    assert [o for _, _, o in ablation_variants("early_stop", 59)] == [{}, {"stop_on": "terminal"}, {"early_stop": False}]
    assert [o for _, _, o in ablation_variants("ddim_eta", 59)] == [
        {}, {"eta": 1.0}, {"stop_on": "terminal"}, {"stop_on": "terminal", "eta": 1.0}]
    # slope 1 is the planners' default, so its columns share the Table 1 episodes (no override)
    assert [(label, m, o) for label, m, o in ablation_variants("pyramid_slope", 59)] == [
        ("DF s=1", "diffusion_forcing", {}), ("DF s=5", "diffusion_forcing", {"pyramid_slope": 5}),
        ("MCTD s=1", "mctd", {}), ("MCTD s=5", "mctd", {"pyramid_slope": 5})]
    with pytest.raises(ConfigError, match="unknown ablation 'depth'"):
        check_ablations(["depth"])


def test_greedy_search_keeps_the_best_child_at_each_depth(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    start, goal = task.task_start_goal(1)
    # depth 1: child 1 best; depth 2: child 1 best; the last score is the planner's final rating.
    scores = [0.1, 0.7, 0.3, 0.2, 0.9, 0.4, 0.55]

    scripted = ScriptedTask(task, scores)
    g = GreedySearch(model, children=3)
    assert g.rows.max_depth == 2
    res = g.plan(scripted, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(0))
    assert res.searches == 6
    # The returned plan is the second child of the last depth (score 0.9), before cutting at the goal.
    np.testing.assert_array_equal(scripted.seen[6], scripted.seen[4])
    assert res.value == 0.55


@pytest.mark.parametrize("eta, searches", [(0.0, 4 + 2), (0.3, 4 + 4)])
def test_greedy_search_reuses_repeated_candidates_only_when_deterministic(small_ckpt, eta, searches):
    model = PlanDenoiser.load(small_ckpt)
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    start, goal = task.task_start_goal(1)
    scripted = ScriptedTask(task, [0.1, 0.7, 0.3, 0.2] + [0.4, 0.9, 0.5, 0.6][:searches - 4] + [0.55])
    g = GreedySearch(model, children=4, guidance_scales=[0.0, 1.0], eta=eta, subplans=2)
    # MCTD's (the release's) DDIM, in the planner and in the registry that builds 05's cells
    assert GreedySearch(model).eta == 0.0 == default_params("greedy", task)["eta"] == default_params("mctd", task)["eta"]
    res = g.plan(scripted, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(0))
    # the root's 4 candidates start from their own noise; below it, at eta 0, children 3 and 4 are
    # children 1 and 2 again (the same scale, parent and deterministic steps) and are not re-simulated
    assert res.searches == searches and len(scripted.seen) == searches + 1
    assert res.value == 0.55


def test_scaling_budgets_map_each_planner_to_its_knob():
    from mctd.sections.scaling import budget_variants

    v = budget_variants({"MCTD": [10, 50], "Diffuser": [25], "Diffuser-Random Search": [5]})
    assert [(m, o) for _, m, o in v] == [("mctd", {"max_search": 10}), ("mctd", {"max_search": 50}),
                                         ("diffuser", {"sampling_steps": 25}),
                                         ("diffuser_random_search", {"samples": 5}), ("diffusion_forcing", {})]
    steep = budget_variants({"MCTD (pyramid slope 5)": [25]})[0]
    assert steep == ("MCTD (pyramid slope 5) | max_search=25", "mctd", {"pyramid_slope": 5, "max_search": 25})
    stochastic = budget_variants({"MCTD (DDIM eta 1)": [25]})[0]
    assert stochastic == ("MCTD (DDIM eta 1) | max_search=25", "mctd", {"eta": 1.0, "max_search": 25})
    with pytest.raises(ConfigError, match="'Greedy'.*MCTD"):
        budget_variants({"Greedy": [1]})


@pytest.mark.parametrize("name", ["greedy_search", "meta_action_sets", "subplan_count", "causal_denoising",
                                  "uct_weight", "jumpiness"])
def test_paper_rows_use_our_column_labels(name):
    from mctd.eval.paper_numbers import paper_rows

    labels = [v[0] for v in ablation_variants(name, 59)]
    tasks = ["pointmaze-medium", "pointmaze-large", "pointmaze-giant"]
    paper = {r["method"] for r in paper_rows(name, tasks)}
    assert paper and paper <= set(labels)


def test_greedy_search_denoises_at_its_eta_in_expansion_and_simulation(small_ckpt, monkeypatch):
    import mctd.planners.greedy as greedy

    model = PlanDenoiser.load(small_ckpt)
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    start, goal = task.task_start_goal(1)
    seen, real = [], greedy.denoise
    monkeypatch.setattr(greedy, "denoise", lambda *a, **k: seen.append(k["eta"]) or real(*a, **k))
    g = GreedySearch(model, children=2, eta=0.3, subplans=2)
    g.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(0))
    assert g.rows.max_depth == 2 and set(seen) == {0.3}
    assert len(seen) == 2 * 2 + 2  # each child expands; those above the last row are simulated too


def test_set_2_is_the_point_mazes_default_meta_action_set_to_the_key():
    from mctd.eval.keys import setting_hash
    from mctd.planners.mctd import POINTMAZE_GUIDANCE

    assert META_ACTION_SETS["Set 2"] == list(POINTMAZE_GUIDANCE)
    assert setting_hash("t", "mctd", {"guidance_scales": META_ACTION_SETS["Set 2"]}) == \
        setting_hash("t", "mctd", {"guidance_scales": list(POINTMAZE_GUIDANCE)})


def test_an_ablation_frame_shows_a_missing_cell_as_a_dash():
    from mctd.sections.ablations import ablation_frame

    rows = [dict(task="pointmaze-medium", metric="success", source="ours", method="W=0", mean=0.5, std=0.1),
            dict(task="pointmaze-large", metric="success", source="ours", method="W=3", mean=0.25, std=0.0),
            dict(task="pointmaze-large", metric="planning_seconds", source="ours", method="W=3", mean=1.234, std=0.5)]
    t = ablation_frame(rows)
    assert t.loc[("pointmaze-medium", "success"), ("ours", "W=0")] == "50 ± 10"
    assert t.loc[("pointmaze-medium", "success"), ("ours", "W=3")] == "—"
    assert t.loc[("pointmaze-large", "planning_seconds"), ("ours", "W=3")] == "1.23 ± 0.5"


def test_a_scaling_budget_that_is_a_table1_cell_reads_table1s_episodes(small_ckpt, tmp_path):
    from mctd.eval.store import EpisodeStore
    from mctd.eval.sweep import run_sweep
    from mctd.sections.scaling import scaling_section

    root = small_ckpt.parent.parent
    table1 = EpisodeStore(tmp_path / "01_maze" / "episodes.jsonl")
    played = run_sweep(table1, "small", ["pointmaze-medium"], ["diffusion_forcing"], [1], [0], checkpoints_root=root,
                       progress=False)
    args = ("small", ["medium"], {"MCTD": []}, [1], [0])  # no budget: Diffusion Forcing's one pass only
    alone = scaling_section(*args, tmp_path / "alone", root, progress=False, run_missing=False)
    read = scaling_section(*args, tmp_path / "04_scaling", root, progress=False, run_missing=False,
                           base_stores=[table1.path])
    assert alone == []  # nothing stored and nothing run
    success = [r for r in read if r["metric"] == "success"]
    assert [(r["method"], r["n"], r["mean"]) for r in success] == [("Diffusion Forcing", 1, played[0]["success"])]
    assert len(EpisodeStore(tmp_path / "04_scaling" / "episodes.jsonl")) == 0  # read through, not copied
