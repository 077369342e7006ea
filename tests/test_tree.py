import math

import pytest

from mctd.errors import ConfigError
from mctd.planners.tree import Node, backpropagate, select_child, uct_score


def tree_with_children(values_visits):
    root = Node(depth=0, row=0, terminal=False, untried=[], visits=sum(v for _, v in values_visits))
    for a, (value, visits) in enumerate(values_visits):
        root.children[a] = Node(depth=1, row=20, terminal=False, untried=[], parent=root, action=a,
                                value=value, visits=visits)
    return root


def test_uct_takes_an_unvisited_child_first():
    root = tree_with_children([(0.9, 5), (0.0, 0), (0.5, 3)])
    assert select_child(root, math.sqrt(2)).action == 1
    assert uct_score(root.children[1], root.visits, 1.0) == math.inf


def test_uct_with_zero_weight_is_greedy_and_weight_explores():
    root = tree_with_children([(0.6, 10), (0.5, 1), (0.1, 10)])
    assert select_child(root, 0.0).action == 0
    # W = sqrt 2: the rarely visited child's bonus sqrt(2 ln 21 / 1) outweighs a 0.1 value gap.
    assert select_child(root, math.sqrt(2)).action == 1
    expected = 0.5 + math.sqrt(2) * math.sqrt(math.log(21) / 1)
    assert uct_score(root.children[1], 21, math.sqrt(2)) == pytest.approx(expected)


def chain():
    root = Node(depth=0, row=0, terminal=False, untried=[])
    a = Node(depth=1, row=20, terminal=False, untried=[], parent=root, action=0)
    root.children[0] = a
    b = Node(depth=2, row=40, terminal=False, untried=[], parent=a, action=0)
    c = Node(depth=2, row=40, terminal=False, untried=[], parent=a, action=1)
    a.children = {0: b, 1: c}
    return root, a, b, c


def test_visit_counts_after_backprop():
    root, a, b, c = chain()
    backpropagate(a, 0.2)
    backpropagate(b, 0.8)
    backpropagate(c, 0.4)
    assert (root.visits, a.visits, b.visits, c.visits) == (3, 3, 1, 1)


def test_max_backup_keeps_the_best_child_and_mean_averages():
    root, a, b, c = chain()
    for node, r in ((b, 0.8), (c, 0.4)):
        backpropagate(node, r, "max")
    assert a.value == pytest.approx(0.8) and root.value == pytest.approx(0.8)
    root, a, b, c = chain()
    for node, r in ((b, 0.8), (c, 0.4)):
        backpropagate(node, r, "mean")
    assert a.value == pytest.approx(0.6) and root.value == pytest.approx(0.6) and c.value == pytest.approx(0.4)
    with pytest.raises(ConfigError, match="max, mean"):
        backpropagate(b, 0.1, "sum")
