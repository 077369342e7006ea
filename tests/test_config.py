import dataclasses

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
    with pytest.raises(ConfigError, match="unknown preset .gpu.; valid choices: cpu, .*cpu_pyramid, cpu_unet, .*, paper, small"):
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
