import csv
import json

import pytest

from mctd.errors import ConfigError
from mctd.sections.benchmark import (BENCHMARK_VARIANTS, TREE_METHODS, paired_faster, planner_label, planning_benchmark,
                                 twin_variants)


def test_sparse_planners_are_labelled_as_fast_mctd_family():
    assert planner_label("mctd", 5) == "Sparse MCTD (k=5)" and planner_label("parallel_mctd", 5) == "Fast-MCTD (k=5)"
    assert planner_label("mctd", 1) == "MCTD" and planner_label("diffusion_forcing", 5) == "Diffusion Forcing (k=5)"


def test_benchmark_runs_every_planner_on_the_same_episodes(tmp_path, small_ckpt, capsys):
    rows = planning_benchmark(["small"], ["medium"], ["mctd", "parallel_mctd", "diffuser"], [1], [0, 1], tmp_path,
                              max_search=3, checkpoints_root=small_ckpt.parent.parent)
    out = capsys.readouterr().out
    assert "diffuser_small/pointmaze-medium" in out  # no Diffuser checkpoint under this root: named, skipped
    get = {(r["method"], r["metric"]): r for r in rows}
    mctd, fast = "Sparse MCTD (k=5)", "Fast-MCTD (k=5)"
    assert get[(mctd, "time_ratio")]["mean"] == 1.0 and get[(mctd, "nfe_ratio")]["mean"] == 1.0
    assert get[(mctd, "success")]["n"] == 2 and get[(fast, "nfe")]["n"] == 2
    ratio = get[(fast, "nfe_median")]["mean"] / get[(mctd, "nfe_median")]["mean"]
    assert abs(get[(fast, "nfe_ratio")]["mean"] - ratio) < 1e-9
    per_nfe = get[(fast, "time_ratio")]["mean"] / get[(fast, "nfe_ratio")]["mean"]
    assert abs(get[(fast, "seconds_per_nfe_ratio")]["mean"] - per_nfe) < 1e-9
    # Twins of the MCTD planners their entries name (x0 guidance, the release's early stop, eta 1 on
    # both; 15 selections per round on Fast-MCTD only) on the same episodes; Diffuser has none.
    twins = {(label, suffix) for method, label in (("mctd", mctd), ("parallel_mctd", fast))
             for suffix, (methods, _) in BENCHMARK_VARIANTS.items() if method in methods}
    assert (mctd, " + stop on simulation, eta 1, gradient every 10, 15 selections per round") not in twins
    for label, suffix in twins:
        assert get[(label + suffix, "success")]["n"] == 2
    assert get[(mctd + " + x0 guidance", "time_ratio")]["mean"] > 0
    assert {k[0] for k in get} == {mctd, fast} | {label + suffix for label, suffix in twins}
    assert len(twins) == 11 and len({k[0] for k in get}) == 13  # 5 Sparse MCTD twins, 6 Fast-MCTD twins
    with open(tmp_path / "planning_benchmark.csv") as f:
        metrics = {r["metric"] for r in csv.DictReader(f)}
    assert {"success", "planning_seconds", "nfe"} <= metrics
    assert (tmp_path / "planning_benchmark.provenance.json").exists()
    episodes = json.loads((tmp_path / "planning_benchmark_episodes.json").read_text())
    labels = {k[0] for k in get}
    assert len(episodes) == 2 * len(labels) and {e["planner"] for e in episodes} == labels
    assert {(e["task_id"], e["seed"]) for e in episodes} == {(1, 0), (1, 1)}


def test_paired_faster_counts_episodes_won_against_the_same_diffuser_episode():
    def ep(planner, seed, s, method="parallel_mctd"):
        return dict(task="t", planner=planner, method=method, task_id=1, seed=seed, planning_seconds=s)
    episodes = [ep("Diffuser (k=5)", 0, 1.0, "diffuser"), ep("Fast", 0, 0.5), ep("Diffuser (k=5)", 1, 1.0, "diffuser"),
                ep("Fast", 1, 2.0), ep("Fast", 2, 0.1), ep("Diffuser-like label", 0, 0.1)]
    # Seed 2 has no Diffuser episode: not compared. The reference is found by method, not label: the
    # Diffuser-like label is one more planner compared (and faster), not a second reference.
    assert paired_faster(episodes) == {("t", "Fast"): (1, 2), ("t", "Diffuser-like label"): (1, 1)}


def test_twin_variants_read_typed_planner_parameters_and_name_bad_input():
    twins = twin_variants([["gradient every 3", "stop_on=simulation", "eta=1", "gradient_every=3"]])
    assert twins == {" + gradient every 3": (TREE_METHODS, {"stop_on": "simulation", "eta": 1, "gradient_every": 3})}
    with pytest.raises(ConfigError, match="twin 'g3': expected key=value, got 'gradient_every'"):
        twin_variants([["g3", "gradient_every"]])
    with pytest.raises(ConfigError, match="twin 'g3': give at least one"):
        twin_variants([["g3"]])


def test_benchmark_without_plain_runs_only_the_twins_of_planners_that_have_them(tmp_path, small_ckpt):
    variants = {" + eta 1": (("parallel_mctd",), {"eta": 1.0})}
    # A preset named twice (as two presets sharing one model would) plans once per (method, model).
    rows = planning_benchmark(["small", "small"], ["medium"], ["mctd", "parallel_mctd"], [1], [0], tmp_path,
                              max_search=3, checkpoints_root=small_ckpt.parent.parent, variants=variants, plain=False)
    # Sparse MCTD has no twin here, so it runs as configured (and stays the ratios' reference).
    mctd, fast = "Sparse MCTD (k=5) [small]", "Fast-MCTD (k=5) [small] + eta 1"
    assert {r["method"] for r in rows} == {mctd, fast}
    assert next(r for r in rows if r["metric"] == "time_ratio" and r["method"] == mctd)["mean"] == 1.0
    episodes = json.loads((tmp_path / "planning_benchmark_episodes.json").read_text())
    assert sorted(e["planner"] for e in episodes) == sorted([mctd, fast])
