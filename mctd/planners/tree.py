"""The search tree of MCTD (paper Sec. 3.4, Algorithm 1): nodes, UCT selection, backpropagation.

A node holds the *whole* plan partially denoised to one row of the scheduling matrix (release);
its children differ by the meta-action (guidance scale) used to denoise the next rows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import torch

from mctd.errors import choice

BACKUPS = ("max", "mean")


@dataclass(eq=False)
class Node:
    depth: int                              # 0 = root (pure noise, no tensor of its own)
    row: int                                # scheduling-matrix row its plan has reached
    terminal: bool                          # row is the last (plan fully denoised)
    untried: list[int]                      # meta-action indices not expanded yet
    parent: "Node | None" = None
    action: int | None = None               # meta-action index that produced this node
    tokens: torch.Tensor | None = None      # (1, T, K) normalised plan tokens at `row`
    children: dict[int, "Node"] = field(default_factory=dict)
    visits: int = 0
    value: float = 0.0                      # backed-up value (max or mean of rewards below)
    value_sum: float = 0.0
    reward: float = 0.0                     # r(x) of this node's own simulation
    simulated: np.ndarray | None = None     # the clean plan its simulation produced (real units)

    @property
    def fully_expanded(self) -> bool:
        return not self.untried

    def path(self) -> list["Node"]:
        """Root -> self."""
        out, node = [], self
        while node is not None:
            out.append(node)
            node = node.parent
        return out[::-1]

    def nodes(self) -> list["Node"]:
        """Self and all descendants, depth first."""
        out = [self]
        for c in self.children.values():
            out += c.nodes()
        return out


def uct_score(child: Node, parent_visits: int, uct_weight: float, virtual: int = 0) -> float:
    """value + W sqrt(ln N_parent / n_child) (Kocsis & Szepesvari 2006); unvisited children: +inf.

    `virtual` visits (parallel MCTD: selections already made this round through `child`) count as
    visits, so the exploration bonus of a child picked this round shrinks.
    """
    n = child.visits + virtual
    if n == 0:
        return math.inf  # the release takes sqrt of a negative number here; we visit them first
    return child.value + uct_weight * math.sqrt(math.log(max(parent_visits, 1)) / n)


def select_child(node: Node, uct_weight: float, virtual: dict | None = None) -> Node:
    """The child maximising UCT (ties: the lowest meta-action index, deterministic).

    `virtual`: {id(node): virtual visits this round}; absent or empty for sequential MCTD.
    """
    v = virtual or {}
    children = [node.children[a] for a in sorted(node.children)]
    parent = node.visits + v.get(id(node), 0)
    scores = [uct_score(c, parent, uct_weight, v.get(id(c), 0)) for c in children]
    return children[int(np.argmax(scores))]


def backpropagate(node: Node, reward: float, backup: str = "max") -> None:
    """Add one visit along node -> root and update values.

    max (release): a node's value is its own reward for a leaf, else the max of its children's values.
    mean (paper, Algorithm 1): the running mean of every reward backed up through the node.
    """
    if backup not in BACKUPS:
        raise choice("backup", backup, BACKUPS)
    node.reward = reward
    while node is not None:
        node.visits += 1
        node.value_sum += reward
        if backup == "mean":
            node.value = node.value_sum / node.visits
        else:
            node.value = max(c.value for c in node.children.values()) if node.children else node.reward
        node = node.parent
