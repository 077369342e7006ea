"""The visual point maze's frames: the compositor against MuJoCo's own renders."""
import numpy as np
import pytest

from mctd.errors import ConfigError
from mctd.tasks.visual_frames import (FAR, SPRITES, BallCompositor, MujocoFrames, fidelity, frame_renderer,
                                      probe_positions, wall_clearance)


@pytest.fixture(scope="module")
def reference():
    frames = {}
    yield lambda maze: frames.setdefault(maze, MujocoFrames(maze))
    for f in frames.values():
        f.close()


def test_a_sprite_reproduces_mujoco_where_it_was_rendered_and_a_few_pixels_away(reference):
    comp = BallCompositor.build("medium", anchor_spacing=12.0, phases=1, progress=False)
    anchors = comp.arrays["anchors"]
    assert len(anchors) >= 4 and comp.half >= 4
    maze_map = reference("medium").env.unwrapped.maze_map
    # where it was rendered the composite is MuJoCo's frame (to rounding); whole pixels away, the
    # ball's parallax (its top nearer the camera than its centre) flips at most one of MuJoCo's 4
    # multisamples of a pixel: <= 255 / 4
    for shift, bound in ((0, 3), (1, 64), (3, 64)):
        at = comp.projection.world(anchors + 0.5 + np.array([shift, -shift]))
        at = at[wall_clearance(maze_map, at) >= 0.75]  # where the ball fits
        assert len(at) >= 3
        err = np.abs(comp.render_batch(at).astype(int) - reference("medium").render_batch(at).astype(int))
        assert err.max() <= bound, (shift, err.max())
    assert (comp.render(FAR) == comp.arrays["background"]).all()


COMMITTED = sorted(p.stem.removeprefix("pointmaze-") for p in SPRITES.glob("pointmaze-*.npz"))


def test_the_medium_sprites_are_committed():
    assert "medium" in COMMITTED  # `python -m mctd sprites medium` (large: `... sprites large`)


@pytest.mark.parametrize("maze", COMMITTED)
def test_the_committed_sprites_are_closer_to_mujoco_than_mujoco_is_to_itself_an_eighth_pixel_on(maze, reference):
    comp = BallCompositor.for_maze(maze)
    ref = reference(maze)
    positions = probe_positions(ref.env.unwrapped.maze_map, 60, seed=1)
    r = fidelity(comp, ref, positions)
    assert r["mean_abs"] < 0.1 and r["mean_abs"] < r["mujoco_eighth_px_mean_abs"], r
    assert r["share_over_32"] < 0.002 and r["centroid_px_median"] < 0.2 and r["centroid_px_max"] < 1.0, r
    batch = comp.render_batch(positions[:5])
    assert all((comp.render(p) == f).all() for p, f in zip(positions[:5], batch))


def test_probe_positions_keep_the_ball_clear_of_every_wall():
    maze_map = np.ones((5, 6), dtype=int)
    maze_map[1:4, 1:5] = 0
    maze_map[2, 2] = 1
    pts = probe_positions(maze_map, 90)
    gaps = wall_clearance(maze_map, pts)
    assert gaps.min() >= 0.75 - 1e-9  # the ball's radius 0.7 + the 0.05 gap
    assert np.mean(np.isclose(gaps, 0.75)) > 0.5  # most of them against a wall or in a corner
    # the clearance itself: a centre in a wall is 0 from it, one a cell's half away from its face 2
    assert wall_clearance(maze_map, [[4.0, 4.0], [0.0, 0.0], [8.0, 0.0]]).tolist() == [0.0, 2.0, 2.0]


def test_an_unknown_renderer_is_named():
    with pytest.raises(ConfigError, match="unknown renderer 'opengl'; valid choices: composite, mujoco"):
        frame_renderer("medium", "opengl")
