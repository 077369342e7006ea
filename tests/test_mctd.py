from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError
from mctd.planners.diffusion_forcing import DiffusionForcing
from mctd.planners.mctd import MCTD
from mctd.planners.registry import build_planner
from mctd.planners.rows import SubplanRows
from mctd.tasks import get_task


@pytest.fixture(scope="module")
def setup(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    task = get_task("pointmaze-medium", frame_stride=model.frame_stride)
    return model, task


def obs_goal(task, task_id=1):
    start, goal = task.task_start_goal(task_id)
    return np.concatenate([start, np.zeros(2)]), goal


def test_rows_each_depth_covers(setup):
    model, _ = setup
    planner = MCTD(model, partial_denoising_steps=20)
    assert planner.matrix.shape[0] - 1 == planner.last_row == 29  # pyramid: K (20) + T (10) rows
    assert planner.rows_of_depth(1) == (0, 20) and planner.rows_of_depth(2) == (20, 29)
    assert planner.max_depth == 2
    # Release sizes: 50 plan tokens, 50 sampling steps -> 99 rows after the first -> depth 5.
    release = SimpleNamespace(plan_tokens=50, schedule=SimpleNamespace(sampling_steps=50), pyramid_slope=1,
                              partial_denoising_steps=20)
    rows = SubplanRows(release)
    assert rows.last_row == 99 and rows.max_depth == 5 and rows.rows_of_depth(5) == (80, 99)


def test_seeded_plan_is_reproducible(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    planner = MCTD(model, max_search=12)
    a = planner.plan(task, obs, goal, torch.Generator().manual_seed(3))
    b = planner.plan(task, obs, goal, torch.Generator().manual_seed(3))
    np.testing.assert_array_equal(a.plan, b.plan)
    assert a.nfe == b.nfe and a.searches == b.searches


def test_tree_shape_and_nfe_accounting(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    planner = MCTD(model, guidance_scales=[0.0, 1.0], max_search=6, early_stop=False)
    res = planner.plan(task, obs, goal, torch.Generator().manual_seed(0))
    nodes = res.tree.nodes()
    assert len(res.tree.children) == 2  # one child per meta-action
    assert all(n.depth == n.parent.depth + 1 for n in nodes[1:])
    # NFE: each expansion denoises its rows one by one; each simulation jumps every 10 rows.
    expected = 0
    for n in nodes[1:]:
        lo, hi = planner.rows_of_depth(n.depth)
        expected += (hi - lo) + (0 if n.terminal else -(-(planner.last_row - hi) // 10))
    assert res.nfe == expected
    assert res.tree.visits == res.searches


def test_early_stop_fires_on_a_goal_reaching_terminal_plan(setup):
    model, task = setup
    obs, goal = obs_goal(task)

    class Always:  # a task wrapper whose evaluator calls every plan a success
        def __getattr__(self, name):
            return getattr(task, name)

        def evaluate_plan(self, plan, start, goal):
            return 0.5

        def goal_step(self, plan, start, goal):  # ... and reaches the goal at its last frame
            return len(plan) - 1

    planner = MCTD(model, max_search=50, stop_on="terminal", subplans=None)  # Algorithm 1 as printed, depth 2
    res = planner.plan(Always(), obs, goal, torch.Generator().manual_seed(0))
    assert res.info["solved"]
    # Unvisited children go first, so every level is filled before the next; the first terminal
    # plan (all are "successes" here) ends the search.
    assert res.searches == len(planner.guidance_scales) * (planner.max_depth - 1) + 1
    never = MCTD(model, max_search=50, stop_on="terminal", subplans=None).plan(task, obs, np.array([1e3, 1e3]),
                                                                              torch.Generator().manual_seed(0))
    assert not never.info["solved"] and never.searches > planner.max_depth
    # The release's rule: the first goal-reaching simulation (the first expansion here) ends it.
    first = MCTD(model, max_search=50).plan(Always(), obs, goal, torch.Generator().manual_seed(0))  # the default
    assert first.info["solved"] and first.searches == 1 and first.info["chosen"].depth == 1
    np.testing.assert_array_equal(first.plan[:-1], first.info["chosen"].simulated)  # + the goal appended
    with pytest.raises(ConfigError, match="unknown stop_on 'leaf'.*terminal.*simulation"):
        MCTD(model, stop_on="leaf")


def test_bad_planner_input_names_the_problem(setup):
    model, task = setup
    with pytest.raises(ConfigError, match="guidance_scales is empty"):
        MCTD(model, guidance_scales=[])
    with pytest.raises(ConfigError, match="unknown method 'beam'.*mctd"):
        build_planner("beam", model, task)
    with pytest.raises(ConfigError, match="unknown mctd parameter 'depth'.*max_search"):
        build_planner("mctd", model, task, {"depth": 3})
    with pytest.raises(ConfigError, match="gradient_every must be >= 1, got 0"):
        build_planner("parallel_mctd", model, task, {"gradient_every": 0})
    for method in ("mctd", "diffusion_forcing", "greedy"):
        with pytest.raises(ConfigError, match="unknown guidance_gradient 'adjoint'.*network.*x0"):
            build_planner(method, model, task, {"guidance_gradient": "adjoint"})


def test_x0_guidance_spends_the_same_nfe_and_steers_like_the_network_gradient(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    plans = {}
    for mode in ("network", "x0"):
        planner, _, _ = build_planner("mctd", model, task, {"guidance_gradient": mode, "max_search": 12,
                                                           "early_stop": False})
        plans[mode] = planner.plan(task, obs, goal, torch.Generator().manual_seed(0))
    assert plans["network"].nfe == plans["x0"].nfe and plans["x0"].searches == 12
    # Same seeds, same tree shape: only the guided children's plans differ (scale 0 is unguided).
    assert not np.allclose(plans["network"].plan, plans["x0"].plan)


def test_the_tree_planners_default_to_the_papers_mctd(setup):
    from mctd.planners.registry import MCTD_SETTINGS
    from mctd.sections.maze import table_columns

    model, task = setup
    for method in ("mctd", "mctd_replanning", "parallel_mctd"):
        planner, _, params = build_planner(method, model, task)
        assert planner.stop_on == "simulation" and planner.eta == 0.0 and planner.max_search == 500
        assert planner.max_depth == 5  # S = 5 subplans, whatever the model's rows
    assert [o for label, m, o in table_columns("table1_pointmaze") if label == "MCTD"] == [{}]  # it is the default
    old = build_planner("mctd", model, task, MCTD_SETTINGS["algorithm1"])[0]
    assert old.stop_on == "terminal" and old.partial_denoising_steps == model.partial_denoising_steps
    # rows per expansion given: they set the depth instead of the default S
    assert build_planner("mctd", model, task, {"partial_denoising_steps": 7})[0].partial_denoising_steps == 7
    assert MCTD(model, partial_denoising_steps=7).partial_denoising_steps == 7
    # the class's own defaults are the registry's: MCTD(model) is the paper's MCTD too
    from mctd.planners.mctd import MCTDSettings
    from mctd.planners.registry import default_params

    defaults = default_params("mctd", task)
    own = {f: getattr(MCTDSettings(), f) for f in MCTDSettings.__dataclass_fields__}
    assert {k: list(v) if isinstance(v, tuple) else v for k, v in own.items()} == \
        {k: defaults[k] for k in own}
    with pytest.raises(ConfigError, match="unknown MCTD setting 'depth'; valid choices: guidance_scales"):
        MCTD(model, depth=3)


def test_pyramid_slope_deepens_the_tree(setup):
    model, task = setup
    flat, steep = (build_planner("mctd", model, task, {"pyramid_slope": s, "subplans": None})[0] for s in (1, 5))
    k, t = model.schedule.sampling_steps, model.plan_tokens
    assert (k, t) == (20, 10) and flat.last_row == 29 and steep.last_row == 65
    assert steep.max_depth == 4 and flat.max_depth == 2
    with pytest.raises(ConfigError, match="pyramid_slope must be >= 1"):
        build_planner("diffusion_forcing", model, task, {"pyramid_slope": 0})


def test_partial_denoising_steps_default_to_the_models_and_are_reported(setup):
    model, task = setup
    assert model.partial_denoising_steps == 20  # absent from the config: the paper's
    cfg = dict(model.config, schedule=dict(model.config["schedule"], partial_denoising_steps=7))
    deep = replace(model, config=cfg)
    for method in ("mctd", "greedy"):
        planner, _, params = build_planner(method, deep, task, {"subplans": None})
        assert planner.partial_denoising_steps == params["partial_denoising_steps"] == 7
        # by default both search trees are the paper's S = 5 subplans deep
        planner, _, params = build_planner(method, deep, task)
        assert planner.rows.max_depth == 5 and params["subplans"] is None
        assert params["partial_denoising_steps"] == 6  # ceil(29 / 5)
    planner, _, params = build_planner("mctd", deep, task, {"partial_denoising_steps": 20})
    assert params["partial_denoising_steps"] == 20 and planner.max_depth == 2
    assert build_planner("mctd", deep, task, {"subplans": None})[0].max_depth == 5  # ceil(29 / 7)


def test_fewer_sampling_steps_shorten_the_pyramid_and_the_search(setup):
    model, task = setup
    k, t = model.schedule.sampling_steps, model.plan_tokens
    few, _, params = build_planner("mctd", model, task, {"sampling_steps": 4, "partial_denoising_steps": 3,
                                                         "early_stop": False, "max_search": 1})
    assert few.last_row == 13 and few.max_depth == 5 and params["sampling_steps"] == 4
    assert model.schedule.sampling_steps == k  # the shared checkpoint model is left as it was
    obs, goal = obs_goal(task)
    res = few.plan(task, obs, goal, torch.Generator().manual_seed(0))
    # One search: the root child's 3 rows of partial denoising, then a jumpy simulation of the
    # remaining rows (interval 10) to the last row.
    assert res.nfe == 3 + 1  # rows 3 -> 13 in one jump
    with pytest.raises(ConfigError, match="sampling_steps"):
        build_planner("mctd", model, task, {"sampling_steps": 0})


def test_eta_adds_noise_to_every_tree_denoise_at_the_same_cost(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    runs = [MCTD(model, max_search=4, early_stop=False, eta=eta).plan(task, obs, goal, torch.Generator().manual_seed(2))
            for eta in (0.0, 1.0)]
    assert runs[0].nfe == runs[1].nfe and runs[0].searches == runs[1].searches == 4
    assert not np.allclose(runs[0].plan, runs[1].plan)
    df = [build_planner("diffusion_forcing", model, task, {"eta": eta})[0].plan(task, obs, goal, torch.Generator().manual_seed(2))
          for eta in (0.0, 1.0)]
    assert not np.allclose(df[0].plan, df[1].plan)


def test_diffusion_forcing_spends_one_pass(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    res = DiffusionForcing(model, guidance_scale=2.0).plan(task, obs, goal, torch.Generator().manual_seed(0))
    assert res.nfe == model.schedule.sampling_steps + model.plan_tokens - 1
    assert res.plan.shape[1] == 2


def test_horizon_not_a_multiple_of_the_frame_stack_is_refused(data_root):
    from mctd.checkpoints import preset_dataset
    from mctd.config import load_preset
    from mctd.diffusion.training import prepare

    preset = load_preset("small", {"data.frame_stack": 7})
    with pytest.raises(ConfigError, match=r"planned frames \(horizon 500 / frame_stride 5\) = 100 is not a multiple of frame_stack = 7"):
        prepare(preset, preset_dataset(preset, "pointmaze-medium", data_root, progress=False))


def test_checkpoint_for_another_maze_is_refused(small_ckpt, tmp_path):
    import shutil

    from mctd.eval.cells import load_model_and_task

    other = tmp_path / "small" / "pointmaze-large"
    shutil.copytree(small_ckpt, other)
    with pytest.raises(ConfigError, match="checkpoint for 'pointmaze-medium' cannot plan 'pointmaze-large'"):
        load_model_and_task("small", "pointmaze-large", tmp_path)


def test_denoise_batches_samples_at_different_rows(setup):
    from mctd.diffusion.sampling import denoise, initial_noise, scheduling_matrix

    model, task = setup
    matrix = scheduling_matrix("pyramid", model.plan_tokens, model.schedule.sampling_steps)
    x = initial_noise(model, 2, torch.Generator().manual_seed(0))
    ctx = model.start_token(torch.zeros(2, 2))
    both = denoise(model, x, ctx, matrix, torch.tensor([0, 5]), torch.tensor([7, 20]), row_stride=3)
    one = denoise(model, x[:1], ctx[:1], matrix, 0, 7, row_stride=3)
    two = denoise(model, x[1:], ctx[1:], matrix, 5, 20, row_stride=3)
    assert torch.allclose(both, torch.cat([one, two]), atol=1e-5)


def test_parallel_round_expands_each_child_once_and_clears_virtual_visits(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    planner = MCTD(model, max_search=12, early_stop=False, parallel_selections=6)
    taken = []
    real_select = planner._select

    def spy(root, budget, generator):
        picks = real_select(root, budget, generator)
        taken.append([(id(n), a) for n, a, _ in picks if a is not None])
        return picks

    planner._select = spy
    res = planner.plan(task, obs, goal, torch.Generator().manual_seed(0))
    assert all(len(r) == len(set(r)) for r in taken)  # no (node, meta-action) twice in a round
    assert len(taken[0]) == 5  # round 1: every root child at once (only 5 exist), sixth pick stops
    # Virtual visits never leak into the tree: visit counts are exactly the searches made.
    assert res.tree.visits == res.searches
    assert all(n.visits == sum(c.visits for c in n.children.values()) + (1 if n.depth else 0)
               for n in res.tree.nodes() if not n.terminal)
    assert res.info["rounds"] < res.searches


def test_parallel_search_spends_the_same_work_per_search_in_fewer_rounds(setup):
    model, task = setup
    obs, goal = obs_goal(task)
    seq = MCTD(model, max_search=10, early_stop=False).plan(task, obs, goal, torch.Generator().manual_seed(4))
    par = MCTD(model, max_search=10, early_stop=False, parallel_selections=5).plan(
        task, obs, goal, torch.Generator().manual_seed(4))
    assert seq.info["rounds"] == seq.searches == 10  # sequential: one selection per round
    assert par.searches == 10 and par.info["rounds"] == 2
    # Both fill the root's five children first (unvisited-first rule), then make five depth-2
    # expansions (placed differently: virtual visits spread them), so the work is the same.
    assert seq.nfe == par.nfe


def test_subplans_set_the_tree_depth_and_store_as_the_rows_they_resolve_to(setup):
    model, task = setup
    assert MCTD(model).last_row == 29
    for s, rows in ((1, 29), (3, 10), (5, 6)):
        planner, _, params = build_planner("mctd", model, task, {"subplans": s})
        assert planner.max_depth == s
        assert params["partial_denoising_steps"] == rows and params["subplans"] is None
    with pytest.raises(ConfigError, match="not both"):
        MCTD(model, subplans=5, partial_denoising_steps=12)
    with pytest.raises(ConfigError, match="subplans must be >= 1"):
        MCTD(model, subplans=0)


def test_planner_warp_threshold_rescores_plans_without_changing_the_task(setup):
    model, task = setup
    start, goal = np.zeros(2), np.array([6.0, 0.0])
    fast = np.stack([np.linspace(1.9, 19.0, 10), np.zeros(10)], axis=1)  # steps of 1.9 (< 2.0, the sparse threshold)
    strict = task.with_evaluator(warp_threshold=1.414)
    assert task.evaluate_plan(fast, start, goal) > 0 and strict.evaluate_plan(fast, start, goal) == 0.0
    assert task.warp_threshold == 2.0 and strict.warp_threshold == 1.414 and strict.maze == task.maze
    with pytest.raises(ConfigError, match="valid choices: warp_threshold, goal_radius"):
        task.with_evaluator(warp_radius=1.0)
    seen = []

    class Spy(MCTD):
        def _plan(self, task, start, goal, generator, elapsed):
            seen.append(task.warp_threshold)
            return super()._plan(task, start, goal, generator, elapsed)

    obs, g = obs_goal(task)
    result = Spy(model, warp_threshold=1e-9, max_search=3).plan(task, obs, g, torch.Generator().manual_seed(0))
    assert seen == [1e-9] and task.warp_threshold == 2.0   # the search scored with the planner's threshold
    assert result.value == 0.0 and all(n.reward == 0.0 for n in result.tree.children.values())
