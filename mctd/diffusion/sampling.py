"""Scheduling matrices and guided DDIM denoising between their rows (paper Sec. 3.1-3.3).

A scheduling matrix has one row per denoising stage and one column per plan token; entries are
sampling indices (K = pure noise .. 0 = clean). Denoising moves a plan from one row to a later row;
`row_stride` > 1 skips rows (jumpy denoising, Sec. 3.3: DDIM can jump between any two levels).
"""
from __future__ import annotations

from typing import Callable

import torch

from mctd.errors import ConfigError, choice
from mctd.diffusion.model import PlanDenoiser

SCHEDULES = ("pyramid", "full_sequence")
# How dJ/dx_t is obtained (issue "Fast planning": cheaper guidance gradients):
# "network": backpropagate J through the x0 predictor (release; one backward pass per call);
# "x0": dJ/dx_t ~= sqrt(abar_t) dJ/dx0_hat, the Jacobian of the posterior mean E[x0 | x_t] =
#       sqrt(abar_t) x_t of unit-variance data (exact for that denoiser); no backward pass.
GUIDANCE_GRADIENTS = ("network", "x0")


def check_guidance_gradient(guidance_gradient: str) -> str:
    """`guidance_gradient` if it is one of GUIDANCE_GRADIENTS (planners check it at construction)."""
    if guidance_gradient not in GUIDANCE_GRADIENTS:
        raise choice("guidance_gradient", guidance_gradient, GUIDANCE_GRADIENTS)
    return guidance_gradient


def scheduling_matrix(kind: str, tokens: int, sampling_steps: int, slope: int = 1) -> torch.Tensor:
    """(rows, tokens) sampling indices.

    pyramid (causal): level[m, t] = clip(K + slope * t - m, 0, K), K + slope * (T - 1) + 1 rows;
        earlier tokens become clean first (semi-autoregressive, Diffusion Forcing). The release's
        slope is 1 on dense plans (10 env steps per token); slope = frame stride keeps that level
        gradient per env step on sparse plans (and the release's ~100 rows for a 500-step plan).
    full_sequence: every token shares level K - m, K + 1 rows (Diffuser-style; "no causal denoising").
    """
    k = sampling_steps
    if int(slope) < 1:
        raise ConfigError(f"pyramid_slope must be >= 1, got {slope!r}")
    if kind == "pyramid":
        m = torch.arange(k + slope * (tokens - 1) + 1)[:, None]
        t = torch.arange(tokens)[None, :]
        return (k + slope * t - m).clamp(0, k)
    if kind == "full_sequence":
        return (k - torch.arange(k + 1))[:, None].repeat(1, tokens)
    raise choice("schedule", kind, SCHEDULES)


# J per plan (lower is better): (normalised plan frames (n, F, D), indices (n,) of those plans in the
# denoised batch) -> (n,). The indices let one objective serve batches with per-sample starts/goals.
Guidance = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]


def denoise(model: PlanDenoiser, tokens: torch.Tensor, context: torch.Tensor, matrix: torch.Tensor,
            row_from, row_to, guidance: Guidance | None = None,
            guidance_scale: torch.Tensor | float = 0.0, row_stride: int = 1, eta: float = 0.0,
            generator: torch.Generator | None = None, inpaint_last: torch.Tensor | None = None,
            guidance_gradient: str = "network", gradient_every: int = 1, inpaint_from: int = -1) -> torch.Tensor:
    """Move normalised plan tokens (B, T, K) from `matrix[row_from]` to `matrix[row_to]`.

    `inpaint_last` (B or 1, D): the plan's final state is held at this value before every network
    call and after every update (Diffuser's goal inpainting); so is every frame from plan frame
    `inpaint_from` on (-1: the last frame only).

    `row_from` / `row_to` are ints or per-sample (B,) tensors (parallel MCTD batches nodes of
    different depths); each DDIM step advances every unfinished sample by `row_stride` rows and
    evaluates the network only on those. Classifier guidance (Sec. 3.2; release):
    eps' = eps + sqrt(1 - abar_next) * scale * dJ/dx_t with J evaluated on the x0 prediction, so
    each sample's scale is its meta-action; `guidance_gradient` picks how dJ/dx_t is computed
    (GUIDANCE_GRADIENTS); `gradient_every` = n > 1 computes it on every n-th DDIM step of this call
    only and reuses each sample's last dJ/dx_t in between (a cheaper guidance gradient: one backward
    pass per n steps). `context` (B, 1, K) is the clean start token.
    """
    check_guidance_gradient(guidance_gradient)
    if row_stride < 1 or gradient_every < 1:
        raise ValueError(f"row_stride and gradient_every must be >= 1, got {row_stride}, {gradient_every}")
    b, dev = tokens.shape[0], tokens.device  # every tensor of the loop on the tokens' device
    scale = torch.as_tensor(guidance_scale, dtype=torch.float32).to(dev).expand(b).reshape(b)
    m = torch.as_tensor(row_from, dtype=torch.long).to(dev).expand(b).clone()
    to = torch.as_tensor(row_to, dtype=torch.long).to(dev).expand(b)
    matrix, context = matrix.to(dev), context.to(dev)
    sched = model.schedule
    x = tokens.clone()

    def inpaint(t):
        if inpaint_last is not None:
            frames = t.view(t.shape[0], -1, model.state_dim)  # (B, plan frames, state): a view of the tokens
            frames[:, inpaint_from:, -inpaint_last.shape[-1]:] = inpaint_last[:, None]
        return t

    x = inpaint(x)
    reuse = guidance is not None and gradient_every > 1
    last_grad, step = torch.zeros_like(x) if reuse else None, 0  # each sample's last dJ/dx_t
    while bool((m < to).any()):
        idx = (m < to).nonzero().squeeze(1)
        nxt = torch.minimum(m[idx] + row_stride, to[idx])
        lv_from, lv_to = matrix[m[idx]], matrix[nxt]
        step_from, step_to = sched.step_of(lv_from), sched.step_of(lv_to)
        index = torch.cat([torch.zeros(len(idx), 1, dtype=torch.long, device=dev), lv_from], dim=1)
        sc = scale[idx]
        guided = guidance is not None and bool((sc != 0).any())
        fresh = step % gradient_every == 0  # else reuse each sample's last gradient
        through_network = guided and fresh and guidance_gradient == "network"
        with torch.set_grad_enabled(through_network):
            x_in = x[idx].detach().requires_grad_(through_network)
            x0 = model.predict_x0(torch.cat([context[idx], x_in], dim=1), index)[:, 1:]
            eps = sched.eps_from_x0(x_in, x0, step_from)
            if through_network:
                j = guidance(model.to_frames(x0), idx)
                (grad,) = torch.autograd.grad((j * sc).sum(), x_in)
        if guided and not fresh:
            grad = last_grad[idx]
        elif guided and not through_network:
            with torch.enable_grad():
                x0_leaf = x0.detach().requires_grad_(True)
                j = guidance(model.to_frames(x0_leaf), idx)
                (grad_x0,) = torch.autograd.grad((j * sc).sum(), x0_leaf)
            grad = sched.alpha_bar(step_from)[..., None].sqrt() * grad_x0
        if guided:
            if reuse:
                last_grad[idx] = grad.detach()
            a_next = sched.alpha_bar(step_to)[..., None]
            eps = eps + (1 - a_next).sqrt() * grad
            x0 = sched.x0_from_eps(x_in, eps, step_from)
        x[idx] = sched.ddim_step(x_in.detach(), x0.detach(), eps.detach(), step_from, step_to, eta, generator)
        x = inpaint(x)
        m[idx] = nxt
        step += 1
    return x


def initial_noise(model: PlanDenoiser, batch: int, generator: torch.Generator | None = None) -> torch.Tensor:
    """Pure-noise plan tokens (B, T, K) on the model's device, drawn on the CPU (`mctd.devices`)."""
    shape = (batch, model.plan_tokens, model.frame_stack * model.state_dim)
    return torch.randn(shape, generator=generator).to(model.device)


def sample_plans(model: PlanDenoiser, start: torch.Tensor, guidance: Guidance | None = None,
                 guidance_scale: torch.Tensor | float = 0.0, schedule: str = "pyramid", row_stride: int = 1,
                 eta: float = 0.0, generator: torch.Generator | None = None,
                 inpaint_goal: torch.Tensor | None = None, guidance_gradient: str = "network",
                 pyramid_slope: int | None = None, inpaint_from: int = -1) -> torch.Tensor:
    """Denoise fresh noise all the way: real-unit plans (B, plan_frames, D) from starts (B, D).

    `inpaint_goal` (B or 1, D, real units): hold the final state at the goal (goal inpainting), and
    every frame from plan frame `inpaint_from` on (-1: the last only).
    `pyramid_slope` None: the model's own (`PlanDenoiser.pyramid_slope`).
    """
    pyramid_slope = model.pyramid_slope if pyramid_slope is None else pyramid_slope
    matrix = scheduling_matrix(schedule, model.plan_tokens, model.schedule.sampling_steps, pyramid_slope)
    x = initial_noise(model, start.shape[0], generator)
    goal = model.normalise(inpaint_goal.float().to(model.device)) if inpaint_goal is not None else None
    x = denoise(model, x, model.start_token(start), matrix, 0, matrix.shape[0] - 1, guidance,
                guidance_scale, row_stride, eta, generator, inpaint_last=goal, guidance_gradient=guidance_gradient,
                inpaint_from=inpaint_from)
    return model.tokens_to_plan(x)
