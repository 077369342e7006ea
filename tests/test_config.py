import dataclasses
import shutil

import pytest

import mctd.config
from mctd.config import load_preset, parse_bool, parse_value
from mctd.errors import ConfigError
from mctd.tasks import get_task


@pytest.mark.parametrize("text,value", [("true", True), ("False", False), ("1", True), ("no", False), (True, True)])
def test_parse_bool_accepts_papermill_strings(text, value):
    assert parse_bool("small", text) is value


def test_parse_bool_rejects_other_strings():
    with pytest.raises(ConfigError, match=r"small = 'maybe'.*true or false"):
        parse_bool("small", "maybe")


def test_parse_value_types():
    assert parse_value("x", "12", int) == 12
    assert parse_value("x", "1e-3", float) == pytest.approx(1e-3)
    assert parse_value("x", "none", int | None) is None
    assert parse_value("x", "[0, 0.1, 2]", list[float]) == [0.0, 0.1, 2.0]
    with pytest.raises(ConfigError, match="not an integer"):
        parse_value("train.steps", "1.5", int)
    with pytest.raises(ConfigError, match="not a number"):
        parse_value("train.lr", "fast", float)


def test_presets_load_and_overrides_are_typed():
    p = load_preset("small", {"train.steps": "7", "train.lr_decay": "cosine"})
    assert p.train.steps == 7 and p.train.lr_decay == "cosine"
    assert load_preset("paper").denoiser["layers"] == 12
    assert load_preset("cpu").data.frame_stride == 5
    steep = load_preset("cpu_pyramid")
    assert steep.schedule.pyramid_slope == 5 and steep.train.init_from == "cpu" and steep.train.pyramid_fraction == 0.5
    assert load_preset("cpu").schedule.pyramid_slope == 1  # the release's pyramid


def test_base_preset_is_inherited_key_by_key():
    long, base = load_preset("cpu_unet_long"), load_preset("cpu_unet")
    assert long.denoiser == base.denoiser and long.data == base.data and long.schedule == base.schedule
    changed = {k for k, v in dataclasses.asdict(long.train).items() if dataclasses.asdict(base.train)[k] != v}
    assert changed == {"steps", "init_from"} and long.train.steps == 24000
    assert load_preset("diffuser_cpu").schedule.timesteps == load_preset("diffuser_paper").schedule.timesteps == 256
    assert load_preset("diffuser_cpu").schedule.sampling_steps == 50


def test_bad_and_cyclic_bases_are_named(tmp_path, monkeypatch):
    (tmp_path / "presets").mkdir()
    (tmp_path / "presets" / "a.yaml").write_text("base: b\ntrain: {steps: 3}\n")
    (tmp_path / "presets" / "b.yaml").write_text("base: a\n")
    (tmp_path / "presets" / "c.yaml").write_text("base: gpu\n")
    monkeypatch.setattr(mctd.config, "PARAMS_DIR", tmp_path)
    with pytest.raises(ConfigError, match="cycle: a -> b -> a"):
        load_preset("a")
    with pytest.raises(ConfigError, match="unknown base of preset 'c': 'gpu'; valid choices: a, b, c"):
        load_preset("c")


def test_unknown_preset_key_and_section_name_choices():
    with pytest.raises(ConfigError, match="unknown preset .gpu.; valid choices: cpu, .*cpu_pyramid, .*cpu_unet, .*, paper, small"):
        load_preset("gpu")
    with pytest.raises(ConfigError, match="unknown train parameter 'stepz'.*steps"):
        load_preset("small", {"train.stepz": 3})
    with pytest.raises(ConfigError, match="unknown preset section 'model'"):
        load_preset("small", {"model.layers": 3})


def test_unknown_task_and_maze():
    with pytest.raises(ConfigError, match="unknown task 'pointmaze-huge'.*pointmaze-giant"):
        get_task("pointmaze-huge")
    from mctd.tasks.pointmaze import PointMaze

    with pytest.raises(ConfigError, match="unknown maze 'tiny'; valid choices: medium, large, giant"):
        PointMaze(maze="tiny")


def write_presets(root, **folders):
    """PARAMS_DIR layout under `root`: folders={"presets": {name: yaml text}, "experiments": {...}},
    with the real performer and visual recipes (every preset names one of each)."""
    for recipes in ("performers", "visual"):
        shutil.copytree(mctd.config.PARAMS_DIR / recipes, root / recipes, dirs_exist_ok=True)
    for folder, files in folders.items():
        (root / folder).mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (root / folder / f"{name}.yaml").write_text(text)
    return root


def test_presets_are_found_in_presets_then_experiments(tmp_path, monkeypatch):
    write_presets(tmp_path, presets={"a": "train: {steps: 3}\n", "c": "train: {steps: 5}\n"},
                  experiments={"b": "base: a\ntrain: {lr: 0.1}\n", "c": "train: {steps: 7}\n"})
    monkeypatch.setattr(mctd.config, "PARAMS_DIR", tmp_path)
    assert mctd.config.preset_names() == ("a", "b", "c")
    assert mctd.config.canonical_preset_names() == ("a", "c")
    b = load_preset("b")                                      # an experiment based on a canonical preset
    assert (b.train.steps, b.train.lr) == (3, 0.1)
    assert load_preset("c").train.steps == 5                  # params/presets/ wins over params/experiments/
    with pytest.raises(ConfigError, match="unknown preset 'd'; valid choices: a, b, c$"):
        load_preset("d")


def test_a_preset_task_mapping_names_the_model_it_plans_with(tmp_path, monkeypatch):
    from mctd.config import model_preset_for

    write_presets(tmp_path, presets={"a": "tasks: {pointmaze-giant: u}\ntrain: {steps: 3}\n",
                                     "u": "train: {steps: 9}\n", "bad": "tasks: {pointmaze-giant: nosuch}\n",
                                     "odd": "model: {layers: 1}\n"},
                  experiments={"v": "base: a\n", "w": "tasks: {pointmaze-giant: a}\n",
                               "x": "tasks: {pointmaze-giant: y}\n", "y": "tasks: {pointmaze-giant: x}\n"})
    monkeypatch.setattr(mctd.config, "PARAMS_DIR", tmp_path)
    assert model_preset_for("a", "pointmaze-giant") == "u"
    assert model_preset_for("a", "pointmaze-medium") == "a"   # an unmapped task falls through
    assert model_preset_for("v", "pointmaze-giant") == "v"    # the mapping is not inherited through base
    assert model_preset_for("w", "pointmaze-giant") == "u"    # followed while the target maps the task too
    assert model_preset_for("diffuser_a", "pointmaze-giant") == "diffuser_a"  # no preset file, no mapping
    assert load_preset("a").train.steps == load_preset("v").train.steps == 3  # `tasks` is no section
    with pytest.raises(ConfigError, match="unknown preset in tasks.pointmaze-giant of preset 'bad': 'nosuch'; "
                                          "valid choices: a, bad, odd, u, v, w, x, y"):
        model_preset_for("bad", "pointmaze-giant")
    with pytest.raises(ConfigError, match="'nosuch'"):
        load_preset("bad")
    with pytest.raises(ConfigError, match="cycle on pointmaze-giant: x -> y -> x"):
        model_preset_for("x", "pointmaze-giant")
    with pytest.raises(ConfigError, match="unknown preset section 'model'"):
        load_preset("odd")


def test_every_committed_task_mapping_names_known_tasks():
    from mctd.config import preset_names, preset_tasks
    from mctd.tasks import TASKS

    unknown = {name: sorted(set(preset_tasks(name)) - set(TASKS)) for name in preset_names()}
    assert {k: v for k, v in unknown.items() if v} == {}


def test_no_canonical_preset_reads_an_experiment():
    """A canonical preset's bases, warm starts and task mappings are canonical presets too."""
    from mctd.config import canonical_preset_names, preset_lineage, preset_tasks

    canonical = set(canonical_preset_names())
    reads = {name: set(preset_lineage(name)) | set(preset_tasks(name).values())
             | {load_preset(name).train.init_from} - {None} for name in canonical}
    assert {name: sorted(r - canonical) for name, r in reads.items() if r - canonical} == {}


def test_init_mode_is_resume_or_warm_start():
    assert load_preset("small").train.init_mode == "resume"
    assert load_preset("small", {"train.init_mode": "warm_start"}).train.init_mode == "warm_start"
    with pytest.raises(ConfigError, match="unknown train.init_mode 'restart'; valid choices: resume, warm_start"):
        load_preset("small", {"train.init_mode": "restart"})


def test_a_preset_names_its_cube_performer_and_recipes_are_files():
    from mctd.performer.training import read_recipe

    assert load_preset("cpu").performer.recipe == "cpu" and load_preset("cube_small").performer.recipe == "small"
    with pytest.raises(ConfigError, match="unknown performer.recipe 'gpu'; valid choices: cpu, paper, small"):
        load_preset("small", {"performer.recipe": "gpu"})
    dql, train, size, episodes = read_recipe("paper")
    assert (dql.critics, dql.candidates, train.steps, size, episodes) == (64, 50, 200_000, "paper", None)
    assert read_recipe("small")[2:] == ("cpu", 3) and read_recipe("cpu")[1].steps == 60_000
    with pytest.raises(ConfigError, match="unknown performer recipe 'huge'"):
        read_recipe("huge")
