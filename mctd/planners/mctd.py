"""Monte Carlo Tree Diffusion (paper Sec. 3, Algorithm 1), sequential or parallel (Fast-MCTD).

One search iteration:
1. Selection: descend by UCT while the node is fully expanded and not terminal.
2. Expansion: pick an untried meta-action (guidance scale) uniformly at random and continue
   denoising the node's plan through the next `partial_denoising_steps` rows of the pyramid
   scheduling matrix with that scale (Sec. 3.1-3.2). Root children start from fresh noise.
3. Simulation: jumpy DDIM (Sec. 3.3) every `jumpy_interval` rows, same scale, to a clean plan,
   scored by the task's plan evaluator r(x).
4. Backpropagation: visits and values up the path (max backup: release; mean: Algorithm 1).
Stops when a fully denoised (terminal) plan reaches the goal (`early_stop`; with `stop_on`
"simulation", when any simulated plan does, as the release does) or after `max_search` iterations.
With `parallel_selections` = P > 1 (Fast-MCTD's parallel MCTD), each round makes up to P selections
against the frozen tree with virtual visits, expands and simulates all of them in one batched
denoiser call, then backpropagates; P = 1 is exactly the sequential algorithm. Final plan: that
solved plan, else the best goal-reaching simulated plan, else the non-warping simulated plan ending
closest to the goal (release).
"""
from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, fields, replace

import numpy as np
import torch

from mctd.diffusion.sampling import check_guidance_gradient, denoise, initial_noise
from mctd.errors import ConfigError, choice
from mctd.planners.base import Planner
from mctd.planners.meta_actions import SearchTargets
from mctd.planners.rows import SubplanRows, depth_overrides
from mctd.planners.tree import BACKUPS, Node, backpropagate, select_child

POINTMAZE_GUIDANCE = (0.0, 0.1, 0.5, 1.0, 2.0)   # release, point maze medium/large
GIANT_GUIDANCE = (0.5, 1.0, 2.0, 3.0, 4.0)       # paper, giant maze
CUBE_GUIDANCE = (1.0, 2.0, 4.0)                  # paper, cubes: per cube (Appendix "Guidance Set")
ANT_GUIDANCE = (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)    # paper, every ant maze (Appendix "Guidance Scales")
STOP_RULES = ("terminal", "simulation")          # which goal-reaching plans end the search early
PAPER_SUBPLANS = 5  # S (Sec. 3.1: "S = 5 and N = 500"); the release: 50 tokens, 20 rows per expansion


@dataclass(frozen=True)
class MCTDSettings:
    """Every parameter of MCTD (paper Appendix "MCTD Hyperparameters"); the defaults are the paper's
    MCTD as the release runs it (Table 1's MCTD row). Grouped: the tree search, the denoising, the
    plan evaluator, object-wise planning. Fields:

        guidance_scales: the meta-action set, one child per scale (release point maze: 0,.1,.5,1,2).
        partial_denoising_steps: schedule rows one expansion advances (given without S, they set the
            depth; None with S None: the model's own, paper 20).
        subplans: the paper's S (Sec. 5.6.3), expansions from noise to a clean plan = the tree's depth;
            sets partial_denoising_steps = ceil(last row / S) (None: use partial_denoising_steps).
            The release's depth is 5 (50 tokens, 20 rows each); the sparse cpu transformer's 10
            tokens give 60 rows, depth 3 at 20 rows, a tree of at most 155 nodes: 500 searches
            never bind there, S = 5 restores the release's depth.
        jumpy_interval: rows skipped per DDIM step in simulation, C (paper: 10).
        max_search: search iterations before giving up (paper: 500).
        uct_weight: exploration weight W (default sqrt 2).
        backup: "max" (release, default) or "mean" (paper's Algorithm 1).
        schedule: "pyramid" (causal; default) or "full_sequence" (ablation: no causal denoising).
        early_stop: stop as soon as a solved plan (see `stop_on`) reaches the goal without warping.
        stop_on: which plans solve the search (STOP_RULES): "terminal" (a fully denoised node's plan)
            or "simulation" (the jumpy simulation of any expanded node: the release's early stop).
        eta: DDIM eta of expansion and simulation (release 0: deterministic given the noise).
        parallel_selections: selections per round against the frozen tree, expanded and simulated
            in one batched call (Fast-MCTD's parallel MCTD); 1 = the paper's sequential MCTD.
        guidance_gradient: "network" (release: backpropagate J through the denoiser) or "x0"
            (sqrt(abar) dJ/dx0, no backward pass; `sampling.GUIDANCE_GRADIENTS`).
        gradient_every: compute the guidance gradient on every n-th DDIM step of an expansion or
            simulation and reuse each plan's last one in between (`sampling.denoise`; 1 = release).
        pyramid_slope: levels between adjacent tokens in the pyramid (`sampling.scheduling_matrix`;
            None: the model's, release 1); it sets the rows, hence with partial_denoising_steps the
            tree depth.
        sampling_steps: DDIM steps K from noise to clean per token (None: the checkpoint's, 50;
            `PlanDenoiser.with_sampling_steps`); fewer steps mean fewer rows, so with
            partial_denoising_steps the tree depth and the NFE per node.
        warp_threshold: the evaluator's largest step between planned frames (None: the task's,
            release 2.0 on 5-step frames). Ours: the point's top speed, 5 x 0.2 x sqrt(2) = 1.41,
            so plans faster than the point can move score 0 (a property of the agent, not the map).
        slide_step: cubes: the evaluator's rule against sliding a resting cube farther than this
            across in one frame (`Cubes.slide_step`; None: the appendix's rules only).
        object_wise: meta-actions are (object, scale) pairs, guidance acting on that object alone
            (Sec. 5.3, Appendix "Object-Wise Guidance": cubes, a set of 3 scales per cube); needs a
            task with `guidance_objects`. False: one holistic J per scale.
        hold_others: with object_wise, each node's plan moves its meta-action's object alone: the
            other objects' entries are overwritten with their start values after denoising
            (`Task.object_plan`; the authors' cube code), and a plan that brings its object to its
            target solves the search (`Task.object_goal_step`; the release stops at the first move
            that completes). Separating each object's moves across plans is then MCTD-Replanning's.
        legal_moves: with hold_others, the meta-actions are the task's moves that can complete
            now (`Task.legal_moves`), each at every scale: objects whose target is free, or, in a
            deadlock (objects on each other's targets: a swap), the blocking objects to temporary
            places (the authors' cube code: one per cube, drawn per search). A move onto an occupied
            target can at best end beside the occupant, which the performer stacks on it (traced on
            double task 4). False: every object to its target.
    """

    # the tree search (Sec. 3.1, 3.4; Algorithm 1)
    guidance_scales: tuple = POINTMAZE_GUIDANCE
    max_search: int = 500
    uct_weight: float = math.sqrt(2)
    backup: str = "max"
    early_stop: bool = True
    stop_on: str = "simulation"
    parallel_selections: int = 1
    # the denoising (Sec. 3.1-3.3)
    subplans: int | None = PAPER_SUBPLANS
    partial_denoising_steps: int | None = None
    jumpy_interval: int = 10
    schedule: str = "pyramid"
    pyramid_slope: int | None = None
    sampling_steps: int | None = None
    eta: float = 0.0
    guidance_gradient: str = "network"
    gradient_every: int = 1
    # the plan evaluator (Sec. 3.5)
    warp_threshold: float | None = None
    slide_step: float | None = None
    # object-wise planning (Sec. 5.3)
    object_wise: bool = False
    hold_others: bool = False
    legal_moves: bool = False

    def with_overrides(self, **overrides) -> "MCTDSettings":
        """These settings with `overrides` (an unknown name is a ConfigError naming the valid ones);
        rows per expansion given without S set the depth (`rows.depth_overrides`)."""
        names = [f.name for f in fields(self)]
        for key in overrides:
            if key not in names:
                raise choice("MCTD setting", key, names)
        return replace(self, **depth_overrides(overrides))


class MCTD(Planner):
    """MCTD with `settings` (MCTDSettings; default: the paper's) and keyword overrides of any of its
    fields: `MCTD(model, max_search=100)` is the paper's MCTD with 100 searches."""

    name = "mctd"

    def __init__(self, model, settings: MCTDSettings | None = None, **overrides):
        st = (settings or MCTDSettings()).with_overrides(**overrides)
        self.settings = st
        evaluator = {k: float(v) for k, v in dict(warp_threshold=st.warp_threshold, slide_step=st.slide_step).items()
                     if v is not None}
        super().__init__(model if st.sampling_steps is None else model.with_sampling_steps(st.sampling_steps),
                         evaluator=evaluator)
        if st.stop_on not in STOP_RULES:
            raise choice("stop_on", st.stop_on, STOP_RULES)
        if st.backup not in BACKUPS:
            raise choice("backup", st.backup, BACKUPS)
        for name in ("jumpy_interval", "max_search", "parallel_selections", "gradient_every"):
            if int(getattr(st, name)) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(st, name)!r}")
        if st.hold_others and not st.object_wise:
            raise ConfigError("hold_others needs object_wise=True (it holds every object but the meta-action's)")
        if st.legal_moves and not st.hold_others:
            raise ConfigError("legal_moves needs hold_others=True (its moves are one object's each)")
        self.guidance_scales = [float(x) for x in st.guidance_scales]
        if not self.guidance_scales:
            raise ConfigError("guidance_scales is empty; MCTD needs at least one meta-action, e.g. [0, 0.1, 0.5, 1, 2]")
        self.guidance_gradient = check_guidance_gradient(st.guidance_gradient)
        self.rows = SubplanRows(self.model, st.schedule, st.pyramid_slope, st.partial_denoising_steps, st.subplans)
        self.schedule, self.pyramid_slope, self.matrix = st.schedule, self.rows.pyramid_slope, self.rows.matrix
        self.last_row, self.partial_denoising_steps = self.rows.last_row, self.rows.partial_denoising_steps
        self.stop_on, self.eta, self.backup, self.early_stop = st.stop_on, float(st.eta), st.backup, bool(st.early_stop)
        self.jumpy_interval, self.max_search, self.uct_weight = int(st.jumpy_interval), int(st.max_search), \
            float(st.uct_weight)
        self.parallel_selections, self.gradient_every = int(st.parallel_selections), int(st.gradient_every)
        self.object_wise, self.hold_others, self.legal_moves = bool(st.object_wise), bool(st.hold_others), \
            bool(st.legal_moves)
        self.actions = [(None, s, 0) for s in self.guidance_scales]  # (object, scale, target); set by _plan

    def meta_actions(self, task, moves: tuple = ()) -> list[tuple[int | None, float, int]]:
        """The children of every node: (object or None, guidance scale, target) (Sec. 3.2; object-wise
        Sec. 5.3). Without `moves`, every object (or the holistic J) to the goal (target 0); with
        `moves` (the objects of `Task.legal_moves`), object moves[k - 1] to its move's target k."""
        if not self.object_wise:
            return [(None, s, 0) for s in self.guidance_scales]
        if task.guidance_objects < 1:
            raise ConfigError(f"object_wise guidance needs a task with objects to guide; {task.name} has none")
        if moves:
            return [(obj, s, k + 1) for k, obj in enumerate(moves) for s in self.guidance_scales]
        return [(obj, s, 0) for obj in range(task.guidance_objects) for s in self.guidance_scales]

    @property
    def max_depth(self) -> int:
        return self.rows.max_depth

    def rows_of_depth(self, depth: int) -> tuple[int, int]:
        return self.rows.rows_of_depth(depth)

    def _new_node(self, parent: Node | None, action: int | None, row: int, tokens) -> Node:
        depth = 0 if parent is None else parent.depth + 1
        terminal = row >= self.last_row
        return Node(depth=depth, row=row, terminal=terminal, parent=parent, action=action, tokens=tokens,
                    untried=[] if terminal else list(range(len(self.actions))))

    def _select(self, root: Node, budget: int, generator) -> list[tuple[Node, int | None, torch.Tensor | None]]:
        """Up to `budget` selections against the frozen tree (Fast-MCTD's parallel selection).

        Each descends by UCT with the round's virtual visits, then takes an untried meta-action
        not yet taken this round (uniformly at random; root children draw fresh noise), or a
        terminal node to revisit (action None). Virtual visits live only in this call.
        """
        virtual, taken, picks = defaultdict(int), defaultdict(set), []
        for _ in range(budget):
            node = root
            while not node.terminal and not [a for a in node.untried if a not in taken[id(node)]]:
                if not node.children:
                    return picks  # every action below here is already taken this round
                node = select_child(node, self.uct_weight, virtual)
            for n in node.path():
                virtual[id(n)] += 1
            if node.terminal:
                picks.append((node, None, None))
                continue
            free = [a for a in node.untried if a not in taken[id(node)]]
            action = free[int(torch.randint(len(free), (1,), generator=generator))]
            taken[id(node)].add(action)
            node.untried.remove(action)
            tokens = node.tokens if node.tokens is not None else initial_noise(self.model, 1, generator)
            picks.append((node, action, tokens))
        return picks

    def _denoise(self, tokens, row_from, row_to, search: SearchTargets, actions: list[int], row_stride: int, generator):
        """Guided DDIM of a batch of plans, each with its own meta-action, between per-plan rows."""
        return denoise(self.model, tokens, search.context.expand(len(actions), -1, -1), self.matrix, row_from, row_to,
                       search.guidance(actions), search.scales(actions), row_stride=row_stride, eta=self.eta,
                       generator=generator, guidance_gradient=self.guidance_gradient, gradient_every=self.gradient_every)

    def _expand(self, picks, search: SearchTargets, generator) -> list[Node]:
        """2. Expansion: each pick's meta-action denoises its node's plan through the next
        `partial_denoising_steps` rows (one batched call); the new children join the tree."""
        actions = [a for _, a, _ in picks]
        rows = [self.rows_of_depth(node.depth + 1) for node, _, _ in picks]
        row_from, row_to = torch.tensor([r[0] for r in rows]), torch.tensor([r[1] for r in rows])
        partial = self._denoise(torch.cat([t for _, _, t in picks]), row_from, row_to, search, actions, 1, generator)
        children = []
        for i, (node, action, _) in enumerate(picks):
            child = self._new_node(node, action, int(row_to[i]), partial[i:i + 1])
            node.children[action] = child
            children.append(child)
        return children

    def _simulate(self, children: list[Node], search: SearchTargets, generator) -> list[float]:
        """3. Simulation: jumpy DDIM (every `jumpy_interval` rows, Sec. 3.3) from each child to a
        clean plan with its meta-action's guidance, scored by the plan evaluator r(x)."""
        actions = [c.action for c in children]
        clean = self._denoise(torch.cat([c.tokens for c in children]), torch.tensor([c.row for c in children]),
                              self.last_row, search, actions, self.jumpy_interval, generator)
        rewards = []
        for i, child in enumerate(children):
            child.simulated = search.finish(self.model.tokens_to_plan(clean[i:i + 1])[0].cpu().numpy(), child.action)
            rewards.append(search.reward(child.simulated, child.action))
        return rewards

    def _backpropagate(self, node: Node, reward: float) -> None:
        """4. Backpropagation: a visit and the value (max or mean backup) along node -> root."""
        backpropagate(node, reward, self.backup)

    def _solves(self, child: Node, reward: float, search: SearchTargets) -> bool:
        """Does this child's plan end the search (early stop): a terminal node's, or with `stop_on`
        "simulation" any simulated plan, that reaches the goal."""
        return (child.terminal or self.stop_on == "simulation") and search.reaches(child.simulated, child.action, reward)

    def _plan(self, task, start, goal, generator, elapsed):
        """Algorithm 1: rounds of 1. selection, 2. expansion, 3. simulation, 4. backpropagation."""
        search = SearchTargets(self, task, start, goal, generator)
        self.actions = search.actions
        root = self._new_node(None, None, 0, None)
        solved, searches, rounds = None, 0, 0
        open_actions = len(root.untried)  # untried meta-actions left anywhere in the tree
        while searches < self.max_search and open_actions > 0 and not (solved and self.early_stop):
            picks = self._select(root, min(self.parallel_selections, self.max_search - searches), generator)
            if not picks:
                break
            rounds += 1
            searches += len(picks)
            grow = [p for p in picks if p[1] is not None]
            children = self._expand(grow, search, generator) if grow else []
            open_actions += sum(len(c.untried) for c in children) - len(grow)
            rewards = self._simulate(children, search, generator) if children else []
            for child, reward in zip(children, rewards):
                self._backpropagate(child, reward)
                if self._solves(child, reward, search) and (solved is None or reward > solved.reward):
                    solved = child
            for node, action, _ in picks:
                if action is None:  # UCT chose a finished plan: revisit its value, no denoising
                    self._backpropagate(node, node.reward)
        best = solved or self._fallback(root, task, search.start_np, search.goal_np)
        return dict(plan=best.simulated, searches=searches, tree=root,
                    info=dict(solved=solved is not None, chosen=best, max_depth=self.max_depth, rounds=rounds))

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
