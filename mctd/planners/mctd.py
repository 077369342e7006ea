"""Monte Carlo Tree Diffusion (paper Sec. 3, Algorithm 1), sequential mode.

One search iteration:
1. Selection: descend by UCT while the node is fully expanded and not terminal.
2. Expansion: pick an untried meta-action (guidance scale) uniformly at random and continue
   denoising the node's plan through the next `partial_denoising_steps` rows of the pyramid
   scheduling matrix with that scale (Sec. 3.1-3.2). Root children start from fresh noise.
3. Simulation: jumpy DDIM (Sec. 3.3) every `jumpy_interval` rows, same scale, to a clean plan,
   scored by the task's plan evaluator r(x).
4. Backpropagation: visits and values up the path (max backup: release; mean: Algorithm 1).
Stops when a fully denoised (terminal) plan reaches the goal (`early_stop`) or after `max_search`
iterations. Final plan: that solved plan, else the best goal-reaching simulated plan, else the
non-warping simulated plan ending closest to the goal (release).
"""
from __future__ import annotations

import math

import numpy as np
import torch

from mctd.diffusion.sampling import SCHEDULES, denoise, initial_noise, scheduling_matrix
from mctd.errors import ConfigError, choice
from mctd.planners.base import Planner
from mctd.planners.guidance import goal_guidance
from mctd.planners.tree import BACKUPS, Node, backpropagate, select_child

POINTMAZE_GUIDANCE = (0.0, 0.1, 0.5, 1.0, 2.0)   # release, point maze medium/large
GIANT_GUIDANCE = (0.5, 1.0, 2.0, 3.0, 4.0)       # paper, giant maze


class MCTD(Planner):
    """Args (paper Appendix, "MCTD Hyperparameters"):
        guidance_scales: the meta-action set, one child per scale (release point maze: 0,.1,.5,1,2).
        partial_denoising_steps: schedule rows one expansion advances (paper: 20).
        jumpy_interval: rows skipped per DDIM step in simulation, C (paper: 10).
        max_search: search iterations before giving up (paper: 500).
        uct_weight: exploration weight W (default sqrt 2).
        backup: "max" (release, default) or "mean" (paper's Algorithm 1).
        schedule: "pyramid" (causal; default) or "full_sequence" (ablation: no causal denoising).
        early_stop: stop as soon as a fully denoised plan reaches the goal without warping.
    """

    name = "mctd"

    def __init__(self, model, guidance_scales=POINTMAZE_GUIDANCE, partial_denoising_steps: int = 20,
                 jumpy_interval: int = 10, max_search: int = 500, uct_weight: float = math.sqrt(2),
                 backup: str = "max", schedule: str = "pyramid", early_stop: bool = True):
        super().__init__(model)
        self.guidance_scales = [float(s) for s in guidance_scales]
        if not self.guidance_scales:
            raise ConfigError("guidance_scales is empty; MCTD needs at least one meta-action, e.g. [0, 0.1, 0.5, 1, 2]")
        if backup not in BACKUPS:
            raise choice("backup", backup, BACKUPS)
        if schedule not in SCHEDULES:
            raise choice("schedule", schedule, SCHEDULES)
        for name, v in (("partial_denoising_steps", partial_denoising_steps), ("jumpy_interval", jumpy_interval),
                        ("max_search", max_search)):
            if int(v) < 1:
                raise ConfigError(f"{name} must be >= 1, got {v!r}")
        self.partial_denoising_steps, self.jumpy_interval = int(partial_denoising_steps), int(jumpy_interval)
        self.max_search, self.uct_weight = int(max_search), float(uct_weight)
        self.backup, self.schedule, self.early_stop = backup, schedule, bool(early_stop)
        self.matrix = scheduling_matrix(schedule, model.plan_tokens, model.schedule.sampling_steps)
        self.last_row = self.matrix.shape[0] - 1

    @property
    def max_depth(self) -> int:
        """Depth of terminal nodes: ceil(last_row / partial_denoising_steps) (release: 5 for 50 tokens)."""
        return -(-self.last_row // self.partial_denoising_steps)

    def rows_of_depth(self, depth: int) -> tuple[int, int]:
        """Schedule rows [from, to] that the expansion creating a depth-`depth` node denoises."""
        lo = (depth - 1) * self.partial_denoising_steps
        return min(lo, self.last_row), min(lo + self.partial_denoising_steps, self.last_row)

    def _new_node(self, parent: Node | None, action: int | None, row: int, tokens) -> Node:
        depth = 0 if parent is None else parent.depth + 1
        terminal = row >= self.last_row
        return Node(depth=depth, row=row, terminal=terminal, parent=parent, action=action, tokens=tokens,
                    untried=[] if terminal else list(range(len(self.guidance_scales))))

    def _denoise(self, tokens, row_from, row_to, scale, stride, ctx, guide, generator):
        return denoise(self.model, tokens, ctx, self.matrix, row_from, row_to, guide if scale else None,
                       scale, row_stride=stride, generator=generator)

    def _plan(self, task, start, goal, generator):
        ctx = self.model.start_token(start)
        guide = goal_guidance(task, self.model, start, goal)
        start_np, goal_np = start[0].numpy(), goal[0].numpy()
        root = self._new_node(None, None, 0, None)
        solved = None
        searches = 0
        open_actions = len(root.untried)  # untried meta-actions left anywhere in the tree
        for searches in range(1, self.max_search + 1):
            if open_actions == 0:  # the whole tree is expanded: nothing left to search
                searches -= 1
                break
            node = root
            while node.fully_expanded and not node.terminal:
                node = select_child(node, self.uct_weight)
            if node.terminal:  # UCT chose a finished plan: revisit its value, no denoising
                backpropagate(node, node.reward, self.backup)
                continue
            action = node.untried.pop(int(torch.randint(len(node.untried), (1,), generator=generator)))
            open_actions -= 1
            scale = self.guidance_scales[action]
            row_from, row_to = self.rows_of_depth(node.depth + 1)
            tokens = node.tokens if node.tokens is not None else initial_noise(self.model, 1, generator)
            child_tokens = self._denoise(tokens, row_from, row_to, scale, 1, ctx, guide, generator)
            child = self._new_node(node, action, row_to, child_tokens)
            node.children[action] = child
            open_actions += len(child.untried)
            # Simulation: jumpy denoising to a clean plan (nothing left to do for a terminal node).
            clean = child_tokens if child.terminal else self._denoise(
                child_tokens, row_to, self.last_row, scale, self.jumpy_interval, ctx, guide, generator)
            child.simulated = self.model.tokens_to_plan(clean)[0].numpy()
            child.noisy = self.model.tokens_to_plan(child_tokens)[0].numpy()
            reward = task.evaluate_plan(child.simulated, start_np, goal_np)
            backpropagate(child, reward, self.backup)
            if child.terminal and reward > 0 and (solved is None or reward > solved.reward):
                solved = child
                if self.early_stop:
                    break
        best = solved or self._fallback(root, task, start_np, goal_np)
        return dict(plan=best.simulated, searches=searches, tree=root,
                    info=dict(solved=solved is not None, chosen=best, max_depth=self.max_depth))

    @staticmethod
    def _fallback(root: Node, task, start, goal) -> Node:
        """Best goal-reaching simulated plan, else the non-warping plan ending nearest the goal."""
        nodes = [n for n in root.nodes() if n.simulated is not None]
        reaching = [n for n in nodes if n.reward > 0]
        if reaching:
            return max(reaching, key=lambda n: n.reward)

        def end_distance(n):
            return float(np.linalg.norm(n.simulated[-1] - goal))

        steady = [n for n in nodes if not task.warps(n.simulated, start)] or nodes
        return min(steady, key=end_distance)
