import csv
import json

import pytest

from mctd.errors import ConfigError
from mctd.eval.paper_numbers import paper_rows
import mctd.eval.provenance as provenance
from mctd.eval.provenance import git_revision, store_names, write_provenance
from mctd.eval.tables import COLUMNS, row, write_table
from mctd.notebook import output_dir, parameters


def test_tidy_table_round_trip(tmp_path):
    rows = [row("pointmaze-medium", "MCTD", "cpu", "success", [1.0, 0.8]),
            *paper_rows("table1_pointmaze", ["pointmaze-medium"], ["MCTD"])]
    path = write_table(rows, tmp_path, "t", percent=("success",))
    with open(path) as f:
        back = list(csv.DictReader(f))
    assert tuple(back[0]) == COLUMNS
    assert float(back[0]["mean"]) == pytest.approx(0.9) and float(back[0]["std"]) == pytest.approx(0.1)
    assert back[1]["source"] == "paper" and float(back[1]["mean"]) == 1.0
    md = (tmp_path / "t.md").read_text()
    assert "| pointmaze-medium | MCTD | cpu | success | 90.0 ± 10.0% | 2 | ours |" in md


def test_provenance_records_revision_parameters_and_machine(tmp_path):
    write_provenance(tmp_path / "p.json", dict(seeds=[0, 1]), 12.34)
    p = json.loads((tmp_path / "p.json").read_text())
    assert p["parameters"] == {"seeds": [0, 1]} and p["wall_seconds"] == 12.3
    assert p["machine"]["cores"] >= 1 and len(p["git_revision"]) >= 7
    assert p["git_revision"] == provenance.STARTED_AT == git_revision()  # nothing committed since import


def test_provenance_names_stores_by_section_not_by_this_machines_path(tmp_path):
    assert store_names([tmp_path / "figures" / "01_maze" / "episodes.jsonl", "01_maze/extra.jsonl"]) == [
        "01_maze/episodes.jsonl", "01_maze/extra.jsonl"]


def test_revision_is_dirty_when_an_input_changed_or_is_new_but_not_for_outputs(tmp_path):
    import subprocess

    def git(*args):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path, check=True,
                       capture_output=True)

    (tmp_path / "mctd").mkdir()
    (tmp_path / "mctd" / "a.py").write_text("x = 1\n")
    git("init", "-q")
    git("add", ".")
    git("commit", "-q", "-m", "a")
    clean = git_revision(tmp_path)
    assert len(clean) == 40 and not clean.endswith("+dirty")
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "t.md").write_text("a table")  # an output
    assert git_revision(tmp_path) == clean
    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints" / "w.safetensors").write_text("weights not yet committed")
    assert git_revision(tmp_path) == clean + "+dirty"


def test_notebook_parameters_parse_papermill_strings():
    p = parameters(dict(small="false", seeds="[0, 1]", samples="5"), dict(small=bool, seeds=list[int], samples=int))
    assert p == dict(small=False, seeds=[0, 1], samples=5)
    with pytest.raises(ConfigError, match="unknown notebook parameter 'smal'"):
        parameters(dict(smal="true"), dict(small=bool))


def test_a_run_writes_figures_only_when_asked_to_publish(tmp_path, monkeypatch):
    import mctd.notebook as nb

    monkeypatch.setattr(nb, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(nb, "RUNS", tmp_path / "runs")
    monkeypatch.setattr(nb, "SMALL_OUT", tmp_path / "runs" / "small")
    assert output_dir("01_maze", small=True) == tmp_path / "runs" / "small" / "01_maze"
    assert output_dir("01_maze", small=False) == tmp_path / "runs" / "01_maze"
    assert output_dir("01_maze", small=False, publish=True) == tmp_path / "figures" / "01_maze"
    with pytest.raises(ConfigError, match="publish=true .* small=true"):
        output_dir("01_maze", small=True, publish=True)


def test_a_default_run_starts_from_the_committed_episodes_and_counts_what_is_missing(tmp_path, monkeypatch):
    import mctd.notebook as nb
    from mctd.eval.store import EpisodeStore

    monkeypatch.setattr(nb, "FIGURES", tmp_path / "figures")
    monkeypatch.setattr(nb, "RUNS", tmp_path / "runs")
    committed = EpisodeStore(tmp_path / "figures" / "01_maze" / "episodes.jsonl")
    for k in ("a", "b"):
        committed.append(dict(key=k, success=1.0))
    out = output_dir("01_maze", small=False)
    run = EpisodeStore(out / "episodes.jsonl")
    assert sorted(run.records) == ["a", "b"]
    run.append(dict(key="c", success=0.0))                   # a record of this run only
    assert nb.seed_store(committed.path, run.path) == 0      # seeding again adds nothing, loses nothing
    assert sorted(EpisodeStore(run.path).records) == ["a", "b", "c"]
    assert "no episode is missing" in nb.closing_summary("01_maze", out)
    for k in ("c", "d", "e"):                                # a sweep with run_missing=False wanted these
        run.mark_missing(k)
    summary = nb.closing_summary("01_maze", out)
    assert "2 episodes are missing" in summary and "-p run_missing true" in summary


def test_an_unknown_papermill_parameter_is_refused_before_any_work():
    injected = ["x = 1", "# Parameters\nsmal = 'true'\nseeds = '[0]'\n"]
    assert nb_injected(injected) == ["smal", "seeds"]
    with pytest.raises(ConfigError, match="unknown notebook parameter 'smal'; valid choices: small, seeds"):
        parameters(dict(small=False, seeds=[0]), dict(small=bool, seeds=list[int]), injected=nb_injected(injected))
    assert parameters(dict(small="true"), dict(small=bool), injected=["small"]) == dict(small=True)


def nb_injected(history):
    from mctd.notebook import injected_names

    return injected_names(history)


def test_a_tidy_table_reads_back_and_prints_wide_with_gaps_marked(tmp_path):
    from mctd.eval.tables import read_table, row, wide_markdown, write_table

    rows = [row("pointmaze-medium", "MCTD", "s", "success", [1.0, 0.5]),
            row("pointmaze-medium", "Diffuser", "s", "success", [0.0, 0.0]),
            row("pointmaze-giant", "Diffuser", "s", "success", [0.2]),
            row("pointmaze-medium", "MCTD", "paper", "success", [1.0], source="paper"),
            row("pointmaze-medium", "MCTD", "s", "nfe", [10.0])]
    back = read_table(write_table(rows, tmp_path, "t"))
    assert back[0]["mean"] == 0.75 and back[0]["n"] == 2 and back[3]["source"] == "paper"
    lines = wide_markdown(back).splitlines()
    assert lines[0] == "| task | MCTD | Diffuser |"
    assert lines[2] == "| medium (ours) | 75 ± 25 (2) | 0 ± 0 (2) |"
    assert lines[3] == "| medium (paper) | 100 ± 0 (1) | — |"
    assert lines[4] == "| giant (ours) | — | 20 ± 0 (1) |" and len(lines) == 5


def test_seeds_cut_short_are_left_out_of_success(tmp_path):
    from mctd.eval.sweep import seed_success

    def rec(seed, task_id, success):
        return dict(seed=seed, task_id=task_id, success=success)

    full = [rec(0, t, float(t > 2)) for t in (1, 2, 3, 4)] + [rec(1, t, 1.0) for t in (1, 2, 3, 4)]
    assert seed_success(full) == [0.5, 1.0]
    assert seed_success(full + [rec(2, 1, 0.0), rec(2, 2, 0.0)]) == [0.5, 1.0]   # seed 2 stopped after 2 tasks
    assert seed_success([rec(3, 1, 1.0), rec(3, 2, 0.0), rec(4, 1, 1.0)]) == [0.5]  # only seed 3 has both tasks
    partial = [rec(5, 1, 0.0), rec(5, 2, 1.0), rec(6, 1, 0.0), rec(6, 2, 0.0)]     # both seeds stopped after task 2
    assert seed_success(partial) == [0.5, 0.0] and seed_success(partial, task_ids=[1, 2, 3]) == []


def test_a_cell_with_no_complete_seed_has_no_row():
    from mctd.eval.sweep import success_rows

    recs = [dict(task="pointmaze-giant", label="MCTD", seed=0, task_id=t, success=0.0) for t in (1, 2)]
    assert success_rows(recs, "s", task_ids=[1, 2, 3, 4, 5]) == []
    assert [r["mean"] for r in success_rows(recs, "s", task_ids=[1, 2])] == [0.0]


def test_table1_columns_name_every_knob_and_take_overrides_on_top():
    from mctd.sections.maze import RELEASE_MCTD, TUNED_MCTD, table_columns
    from mctd.sections.paper_table import column_setting

    cols = table_columns("table1_pointmaze")
    labels = [c[0] for c in cols]
    assert len(set(labels)) == len(labels) and labels[:5] == ["Diffuser", "Diffuser-Replanning",
                                                              "Diffuser-Random Search", "Diffusion Forcing",
                                                              "Diffusion Forcing (tuned)"]
    by_label = {label: (m, o) for label, m, o in cols}
    assert by_label["MCTD"] == ("mctd", RELEASE_MCTD) and by_label["MCTD (tuned)"] == ("mctd", TUNED_MCTD)
    assert by_label["Diffusion Forcing (tuned)"][1]["eta"] == TUNED_MCTD["eta"]  # the same sampler knob
    budget = table_columns("table1_pointmaze", ["mctd"], {"mctd": {"max_search": 10}})
    assert [c[0] for c in budget] == ["MCTD", "MCTD (tuned)"] and all(c[2]["max_search"] == 10 for c in budget)
    assert RELEASE_MCTD.get("max_search") is None  # the override did not leak into the table's definition
    assert column_setting("cpu", 5, {"eta": 1.0, "stop_on": "simulation"}) == \
        "cpu preset, 5 tasks per seed; eta=1.0, stop_on=simulation"
    assert column_setting("cpu", 5, {}) == "cpu preset, 5 tasks per seed"
    with pytest.raises(ConfigError, match="valid choices: table1_pointmaze"):
        table_columns("table9")


def test_table1_claims_are_judged_from_our_rows_only():
    from mctd.sections.maze import check_claims

    def cell(task, method, mean, std, source="ours"):
        return dict(task=f"pointmaze-{task}", method=method, setting="", metric="success", mean=mean, std=std,
                    n=10, source=source)

    rows = [cell("large", "MCTD", 0.9, 0.1), cell("large", "Diffusion Forcing", 0.5, 0.1),
            cell("large", "Diffuser", 0.1, 0.1), cell("giant", "MCTD", 0.5, 0.1),
            cell("giant", "Diffusion Forcing", 0.6, 0.1), cell("giant", "Diffuser", 0.0, 0.0),
            cell("medium", "Diffuser", 0.1, 0.05), cell("medium", "Diffuser-Random Search", 0.2, 0.1),
            cell("large", "Diffuser-Random Search", 0.5, 0.2), cell("giant", "MCTD", 1.0, 0.0, "paper")]
    got = {(v["claim"].split()[0] + v["claim"].split()[-1], v["maze"]): v["verdict"] for v in check_claims(rows)}
    assert got[("MCTDDiffuser", "large")] == "confirmed"
    assert got[("MCTDDiffuser", "giant")] == "not confirmed"      # DF above MCTD; the paper row is ignored
    assert got[("Diffuser-RandomDiffuser", "medium")] == "confirmed"  # 10 points apart, within a std of 10
    assert got[("Diffuser-RandomDiffuser", "large")] == "not confirmed"
    assert got[("Diffuser-RandomDiffuser", "giant")] == "no cell"


def test_paper_layout_puts_ours_beside_the_papers_per_maze():
    from mctd.sections.paper_table import paper_layout

    rows = [row("pointmaze-large", "MCTD", "s", "success", [1.0, 0.5]),
            row("pointmaze-large", "MCTD (tuned)", "s", "success", [1.0]),
            dict(task="pointmaze-large", method="MCTD", setting="paper", metric="success", mean=0.98, std=0.06, n=10,
                 source="paper"),
            row("pointmaze-large", "MCTD", "s", "nfe", [10.0])]
    lines = paper_layout(rows).splitlines()
    assert lines[0] == "| method | large (ours) | large (paper) |"
    assert lines[2] == "| MCTD | 75 ± 25 (2) | 98 ± 6 (10) |" and lines[3] == "| MCTD (tuned) | 100 ± 0 (1) | — |"
    assert len(lines) == 4  # the nfe row is not a success cell


def test_model_comparison_puts_each_cell_beside_the_other_models_and_the_papers():
    from mctd.sections.maze import model_comparison

    paper = dict(task="pointmaze-medium", method="Diffuser", setting="paper", metric="success", mean=0.58, std=0.06,
                 n=10, source="paper")
    dense = [row("pointmaze-medium", "Diffuser", "s", "success", [0.6, 0.4]),
             row("pointmaze-large", "Diffuser", "s", "success", [0.2]), paper]
    twin = [row("pointmaze-medium", "Diffuser", "s", "success", [0.2]),
            row("pointmaze-medium", "Diffuser-Replanning", "s", "success", [0.8])]
    lines = model_comparison(dense, twin, ("dense", "sparse")).splitlines()
    assert lines[0] == "| method | maze | dense | sparse | paper |"
    assert lines[2] == "| Diffuser | medium | 50 ± 10 (2) | 20 ± 0 (1) | 58 ± 6 (10) |"
    assert lines[3] == "| Diffuser | large | 20 ± 0 (1) | — | — |"
    assert len(lines) == 4  # a column only the other model has is not a row
    empty = model_comparison([paper], twin, ("dense", "sparse")).splitlines()  # nothing of ours stored yet
    assert empty[2:] == ["| Diffuser | medium | — | 20 ± 0 (1) | 58 ± 6 (10) |"]


@pytest.mark.parametrize("small, preset, model", [(False, "paper", "diffuser_paper"), (True, "small", "diffuser_small")])
def test_paper_diffuser_runs_the_diffuser_columns_in_their_own_folder_beside_the_main_tables(small, preset, model,
                                                                                              tmp_path, monkeypatch):
    from mctd.sections import maze

    calls = []

    def fake_table(name, preset, mazes, task_ids, seeds, out_dir, methods, **kw):
        calls.append(dict(preset=preset, mazes=mazes, out_dir=out_dir, methods=methods))
        value = 0.6 if out_dir.name == "paper_diffuser" else 0.2
        return [row(f"pointmaze-{m}", "Diffuser", "s", "success", [value]) for m in mazes]

    monkeypatch.setattr(maze, "maze_table", fake_table)
    p = dict(small=small, preset="small" if small else "cpu", mazes=["medium", "giant"], tables=["table1_pointmaze"],
             task_ids=[1], seeds=[0], run_missing=False, max_search=None)
    tables = maze.MazeTables(p, tmp_path)
    tables.table("table1_pointmaze")
    lines = tables.paper_diffuser(["medium"]).splitlines()
    assert calls[1] == dict(preset=preset, mazes=["medium"], out_dir=tmp_path / "paper_diffuser",
                            methods=["diffuser", "diffuser_replanning", "diffuser_random_search"])
    assert lines[0].startswith(f"| method | maze | {model} | ")
    assert lines[2:] == ["| Diffuser | medium | 60 ± 0 (1) | 20 ± 0 (1) | — |"]
    assert tables.shown["table1_pointmaze"][0]["mean"] == 0.2  # the main table's rows stay the claims' rows
    assert (tmp_path / "paper_diffuser" / "diffuser_models.md").read_text().splitlines() == lines


def test_cost_rows_give_medians_beside_means_with_the_episode_count():
    from mctd.eval.sweep import cost_rows

    secs = [1.0, 2.0, 3.0, 100.0]  # one search that spent its whole budget
    recs = [dict(task="pointmaze-giant", label="Fast-MCTD", planning_seconds=s, nfe=10 * s, searches=1) for s in secs]
    got = {r["metric"]: r for r in cost_rows(recs, "")}
    assert got["planning_seconds"]["mean"] == 26.5 and got["planning_seconds_median"]["mean"] == 2.5
    assert got["nfe_median"]["mean"] == 25.0 and got["planning_seconds_median"]["n"] == 4


def test_provenance_records_the_revision_the_run_started_with(tmp_path, monkeypatch):
    monkeypatch.setattr(provenance, "STARTED_AT", "0123abc")  # HEAD moved on while a long run ran
    write_provenance(tmp_path / "p.json", {}, 1.0)
    assert json.loads((tmp_path / "p.json").read_text())["git_revision"] == "0123abc"


def test_a_table_shown_as_committed_neither_matches_nor_differs(tmp_path):
    from mctd.eval.compare import COMMITTED_MARK, compare_folders, report_lines

    committed, rebuilt = tmp_path / "figures", tmp_path / "runs"
    rows = [row("pointmaze-medium", "MCTD", "cpu", "success", [1.0, 0.8, 0.6])]
    write_table(rows, committed, "same")
    write_table(rows, committed, "measured")
    write_table(rows, committed, "lost")
    write_table(rows, rebuilt, "same")
    (rebuilt / f"measured{COMMITTED_MARK}").write_text("shown as committed\n")
    r = {x["table"]: x for x in compare_folders(committed, rebuilt)}
    assert r["same"]["identical"] is True and r["measured"]["identical"] is None and r["lost"]["identical"] is False
    lines = report_lines(list(r.values()))
    assert "measured: shown as committed (a default run does not measure it; FULL=true does)" in lines
    assert "lost: not rebuilt" in lines
