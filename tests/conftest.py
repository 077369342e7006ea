import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def data_root(tmp_path_factory):
    """A session-wide dataset cache so tiny datasets are generated once."""
    return tmp_path_factory.mktemp("mctd-cache")


@pytest.fixture(scope="session")
def small_ckpt(tmp_path_factory, data_root):
    """The small preset trained once on a tiny medium-maze dataset (seconds)."""
    from mctd.config import load_preset
    from mctd.checkpoints import train_checkpoint

    out = tmp_path_factory.mktemp("ckpt") / "small" / "pointmaze-medium"
    train_checkpoint(load_preset("small"), "pointmaze-medium", out, data_root, progress=False)
    return out


@pytest.fixture(scope="session")
def diffuser_ckpt(tmp_path_factory, data_root):
    """The diffuser_small preset (temporal U-Net) trained once on a tiny medium-maze dataset."""
    from mctd.config import load_preset
    from mctd.checkpoints import train_checkpoint

    out = tmp_path_factory.mktemp("ckpt") / "diffuser_small" / "pointmaze-medium"
    train_checkpoint(load_preset("diffuser_small"), "pointmaze-medium", out, data_root, progress=False)
    return out
