import numpy as np
import pytest
import torch
import torch.nn.functional as F

import mctd.planners.mctd as mctd_module
from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.unet import Mish
from mctd.eval.profile import PHASES, profile_plans
from mctd.planners.registry import build_planner
from mctd.tasks import get_task


def test_fast_mish_is_torch_mish_in_value_and_gradient():
    x = torch.cat([torch.linspace(-100, 100, 20001), torch.tensor([-1e4, 1e4, 0.0])]).requires_grad_(True)
    with torch.no_grad():  # the in-place path planning takes
        fast = Mish()(x)
    assert torch.allclose(fast, F.mish(x.detach()), rtol=1e-5, atol=1e-6)
    ours, ref = Mish()(x), F.mish(x)
    assert torch.isfinite(ours).all()
    assert torch.allclose(ours, ref, rtol=1e-5, atol=1e-6)
    (g_ours,) = torch.autograd.grad(ours.sum(), x)
    (g_ref,) = torch.autograd.grad(ref.sum(), x)
    assert torch.allclose(g_ours, g_ref, rtol=1e-4, atol=1e-5)


@pytest.fixture(scope="module")
def setup(small_ckpt):
    model = PlanDenoiser.load(small_ckpt)
    return model, get_task("pointmaze-medium", frame_stride=model.frame_stride)


def test_profile_phases_add_up_to_the_plans_and_leave_the_plan_unchanged(setup):
    model, task = setup
    originals = [(mctd_module, "denoise"), (torch.autograd, "grad"), (mctd_module, "backpropagate"),
                 (PlanDenoiser, "predict_x0"), (PlanDenoiser, "tokens_to_plan"), (mctd_module.MCTD, "_select"),
                 (mctd_module.MCTD, "_new_node"), (type(task), "evaluate_plan"), (type(task), "warps")]
    before = [getattr(obj, name) for obj, name in originals]
    fallback = vars(mctd_module.MCTD)["_fallback"]  # a staticmethod, and one again afterwards
    params = dict(max_search=12, parallel_selections=4, stop_on="simulation", eta=1.0, gradient_every=2)
    planner, _, _ = build_planner("parallel_mctd", model, task, params)
    start, goal = task.task_start_goal(1)
    plain = planner.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(3))
    out = profile_plans(planner, task, [(1, 3)])
    seconds = out["seconds"]
    assert set(seconds) == set(PHASES) and all(v >= 0 for v in seconds.values())
    assert sum(seconds.values()) == pytest.approx(sum(out["wall_seconds"]), rel=0.02)
    assert seconds["forward"] > 0 and seconds["guidance"] > 0 and seconds["tree"] > 0
    assert sum(out["forward_calls_by_batch"].values()) > 0 and max(out["forward_calls_by_batch"]) <= 4
    # the instrumentation is gone afterwards and did not change the search
    assert all(getattr(obj, name) is was for (obj, name), was in zip(originals, before))
    assert vars(mctd_module.MCTD)["_fallback"] is fallback
    again = planner.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(3))
    assert np.array_equal(plain.plan, again.plan) and plain.nfe == again.nfe
