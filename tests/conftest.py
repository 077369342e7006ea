import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def data_root(tmp_path_factory):
    """A session-wide dataset cache so tiny datasets are generated once."""
    return tmp_path_factory.mktemp("mctd-cache")
