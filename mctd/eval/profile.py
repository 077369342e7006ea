"""Where a tree planner's seconds go (issue 40): each plan's wall time split into phases.

Phases, timed by wrapping the functions that do them for the duration of `profile_plans` only:
- forward: the denoiser's network (`PlanDenoiser.predict_x0`), also by batch size;
- guidance: J on the predicted frames and its gradient (`torch.autograd.grad` inside `denoise`);
- ddim: the rest of `sampling.denoise` (the DDIM update, schedule lookups, indexing);
- evaluation: decoding tokens to plans and the task's plan evaluator (r(x), goal and warp tests);
- tree: selection, node creation and backpropagation (the tree bookkeeping);
- other: everything else in `Planner.plan` (Python glue), the remainder.
Nested time is charged to the innermost phase only, so the phases add up to the plan's wall time.
"""
from __future__ import annotations

import time
from collections import defaultdict
from contextlib import ExitStack, contextmanager

import numpy as np
import torch

import mctd.diffusion.sampling as sampling
import mctd.planners.mctd as mctd_module
from mctd.diffusion.model import PlanDenoiser

PHASES = ("forward", "guidance", "ddim", "evaluation", "tree", "other")


class PhaseClock:
    """Exclusive time per phase: entering a phase pauses the enclosing one."""

    def __init__(self):
        self.seconds = defaultdict(float)
        self.forward_by_batch = defaultdict(list)   # batch size -> forward seconds of each call
        self._stack: list[list] = []                # [phase, started at, time of nested phases]

    @contextmanager
    def phase(self, name: str):
        t0 = time.perf_counter()
        self._stack.append([name, t0, 0.0])
        try:
            yield
        finally:
            _, start, nested = self._stack.pop()
            total = time.perf_counter() - start
            self.seconds[name] += total - nested
            if self._stack:
                self._stack[-1][2] += total

    def wrap(self, name: str, fn, by_batch: bool = False):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            with self.phase(name):
                out = fn(*args, **kwargs)
            if by_batch:
                self.forward_by_batch[int(args[1].shape[0])].append(time.perf_counter() - t0)
            return out
        return timed


@contextmanager
def _patched(obj, name: str, value):
    # a class's own attribute as stored (a staticmethod stays one when it is put back)
    old = vars(obj)[name] if isinstance(obj, type) and name in vars(obj) else getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, old)


@contextmanager
def instrumented(clock: PhaseClock, task):
    """Route the planner's phases through `clock` (see the module docstring)."""
    grad = torch.autograd.grad
    patches = [
        (PlanDenoiser, "predict_x0", clock.wrap("forward", PlanDenoiser.predict_x0, by_batch=True)),
        (mctd_module, "denoise", clock.wrap("ddim", sampling.denoise)),
        (torch.autograd, "grad", clock.wrap("guidance", grad)),
        (mctd_module.MCTD, "_select", clock.wrap("tree", mctd_module.MCTD._select)),
        (mctd_module.MCTD, "_new_node", clock.wrap("tree", mctd_module.MCTD._new_node)),
        (mctd_module.MCTD, "_fallback", staticmethod(clock.wrap("tree", mctd_module.MCTD._fallback))),
        (mctd_module, "backpropagate", clock.wrap("tree", mctd_module.backpropagate)),
        (PlanDenoiser, "tokens_to_plan", clock.wrap("evaluation", PlanDenoiser.tokens_to_plan)),
    ]
    cls = type(task)  # the class: a planner may plan on a copy (`Task.with_evaluator`)
    for method in ("evaluate_plan", "goal_step", "object_plan", "object_goal_step", "warps"):
        if hasattr(cls, method):
            patches.append((cls, method, clock.wrap("evaluation", getattr(cls, method))))
    with ExitStack() as stack:
        for patch in patches:
            stack.enter_context(_patched(*patch))
        yield


def profile_plans(planner, task, episodes: list[tuple[int, int]]) -> dict:
    """Plan each (task id, seed) once from its start to its goal, with phases timed.

    Returns seconds per phase summed over plans, the plans' wall seconds, and the median forward
    seconds by batch size; the planner's own outcome is not changed by the timing.
    """
    clock = PhaseClock()
    walls = []
    with instrumented(clock, task):
        for task_id, seed in episodes:
            start, goal = task.task_start_goal(task_id)
            state = np.concatenate([start, np.zeros(len(start))])
            t0 = time.perf_counter()
            with clock.phase("other"):
                planner.plan(task, state, goal, torch.Generator().manual_seed(seed))
            walls.append(time.perf_counter() - t0)
    total = sum(walls)
    return dict(seconds={p: clock.seconds[p] for p in PHASES}, share={p: clock.seconds[p] / total for p in PHASES},
                wall_seconds=walls,
                forward_ms_by_batch={b: 1e3 * float(np.median(v)) for b, v in sorted(clock.forward_by_batch.items())},
                forward_calls_by_batch={b: len(v) for b, v in sorted(clock.forward_by_batch.items())})


def median_seconds(fn, repeats: int) -> float:
    """Median wall seconds of `repeats` calls of `fn` after one warm-up call."""
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def gemm_shapes(net: torch.nn.Module, x: torch.Tensor, step: torch.Tensor) -> list[tuple[int, int, int]]:
    """(M, K, N) of the matrix product each linear layer and convolution of one forward amounts to:
    a Linear on (..., K) rows, a Conv1d as im2col (B L, C_in k) @ (C_in k, C_out), attention's
    input projection (rows, d) @ (d, 3d). Read with the composite (non-fused) path, same arithmetic."""
    shapes, hooks = [], []

    def record(module, inputs, output):
        a = inputs[0]
        if isinstance(module, torch.nn.Conv1d):
            k = module.kernel_size[0]
            shapes.append((a.shape[0] * output.shape[-1], module.in_channels * k, module.out_channels))
        elif isinstance(module, torch.nn.MultiheadAttention):
            shapes.append((a.shape[0] * a.shape[1], module.embed_dim, 3 * module.embed_dim))
        else:
            shapes.append((a.numel() // a.shape[-1], module.in_features, module.out_features))

    for m in net.modules():
        if isinstance(m, (torch.nn.Linear, torch.nn.Conv1d, torch.nn.MultiheadAttention)):
            hooks.append(m.register_forward_hook(record))
    try:
        with torch.enable_grad():
            net(x.clone().requires_grad_(True), step)
    finally:
        for h in hooks:
            h.remove()
    return shapes


def forward_efficiency(model: PlanDenoiser, batch: int, repeats: int = 20, seed: int = 0) -> dict:
    """The denoiser's forward at `batch` plans against plain matrix products of its layers' shapes.

    gemm_flops: 2 M K N summed over `gemm_shapes`; forward_ms: median no-grad forward (the path
    planning takes); gemm_ms: the median time of those products run alone, summed; efficiency =
    gemm_ms / forward_ms, the forward's FLOP rate as a share of the same-shape matmuls' rate.
    """
    g = torch.Generator().manual_seed(seed)
    tokens = model.plan_tokens + 1
    x = torch.randn(batch, tokens, model.frame_stack * model.state_dim, generator=g)
    step = torch.randint(0, model.schedule.timesteps, (batch, tokens), generator=g)
    shapes = gemm_shapes(model.net, x, step)
    with torch.no_grad():
        forward = median_seconds(lambda: model.net(x, step), repeats)
    gemm = 0.0
    for m, k, n in shapes:
        a, b = torch.randn(m, k, generator=g), torch.randn(k, n, generator=g)
        gemm += median_seconds(lambda: a @ b, repeats)
    flops = sum(2 * m * k * n for m, k, n in shapes)
    return dict(batch=batch, gemm_flops=flops, forward_ms=1e3 * forward, gemm_ms=1e3 * gemm,
                forward_gflops=flops / forward / 1e9, gemm_gflops=flops / gemm / 1e9, efficiency=gemm / forward)
