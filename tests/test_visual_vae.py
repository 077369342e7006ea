"""The visual point maze's VAE: the ball-weighted loss, training that resumes exactly, loading."""
import json

import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.tasks.visual_frames import BallCompositor
from mctd.visual.training import VAETrainConfig, load_vae, train_vae
from mctd.visual.vae import FrameVAE, VAEConfig

TINY = VAEConfig(channels=(4, 8))


@pytest.fixture(scope="module")
def renderer():
    return BallCompositor.for_maze("medium")


def test_the_ball_pixels_weigh_ball_weight_times_the_rest(renderer):
    frames = torch.from_numpy(renderer.render_batch([[0.0, 0.0], [12.0, 13.0]]))
    background = torch.from_numpy(renderer.arrays["background"])
    ball = (frames.float() - background.float()).abs().amax(-1) > 8
    assert 8 <= ball[0].sum() <= 40 and 8 <= ball[1].sum() <= 40  # a few pixels: the ball
    torch.manual_seed(0)
    vae = FrameVAE(TINY)
    g = lambda: torch.Generator().manual_seed(1)  # noqa: E731  (the same z both times)
    vae.config.ball_weight = 1.0
    _, plain, kl = vae.loss(frames, background, g())
    vae.config.ball_weight = 50.0
    _, weighted, kl2 = vae.loss(frames, background, g())
    recon = vae.decode(vae.encode(frames)[0] + (0.5 * vae.encode(frames)[1]).exp()
                       * torch.randn((2, 8), generator=g()))
    err = (recon - FrameVAE.pixels(frames)) ** 2
    on_ball = (err * ball[:, None]).sum((1, 2, 3)).mean()
    assert weighted.item() == pytest.approx(plain.item() + 49 * on_ball.item(), rel=1e-4)
    assert kl.item() == pytest.approx(kl2.item())


def test_training_resumes_exactly_and_the_loss_falls(renderer, tmp_path):
    positions = np.random.default_rng(0).uniform(0, 20, (500, 2))
    cfg = VAETrainConfig(steps=40, batch_size=8, log_every=10, checkpoint_every=20)
    straight = train_vae(positions, renderer, tmp_path / "a", TINY, cfg, data=dict(maze="medium"), progress=False)
    train_vae(positions, renderer, tmp_path / "b", TINY, cfg, data=dict(maze="medium"), max_steps=20, progress=False)
    resumed = train_vae(positions, renderer, tmp_path / "b", TINY, cfg, data=dict(maze="medium"), progress=False)
    assert straight["step"] == resumed["step"] == 40
    logs = [[json.loads(x) for x in (tmp_path / d / "train_log.jsonl").read_text().splitlines()] for d in "ab"]
    strip = lambda log: [{k: v for k, v in e.items() if k != "seconds"} for e in log]  # noqa: E731
    assert strip(logs[0]) == strip(logs[1])  # the resumed run continued exactly
    vae, config = load_vae(tmp_path / "a")
    torch.manual_seed(0)
    untrained = FrameVAE(TINY)  # the weights training started from (seeded the same)
    untrained.set_background(torch.from_numpy(renderer.arrays["background"]))
    frames = torch.from_numpy(renderer.render_batch(positions[:64]))
    background = torch.from_numpy(renderer.arrays["background"])
    with torch.no_grad():
        before, after = (m.loss(frames, background, torch.Generator().manual_seed(3))[1] for m in (untrained, vae))
    assert after < before  # the reconstruction of fixed frames improved
    assert config["kind"] == "visual VAE" and vae.config.channels == (4, 8)
    with pytest.raises(ConfigError, match="another VAE or data"):
        train_vae(positions, renderer, tmp_path / "b", TINY, cfg, data=dict(maze="large"), progress=False)


def test_the_position_estimator_learns_a_positions_code_and_reports_world_units():
    from mctd.visual.readouts import PositionEstimator, fit

    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 20, (3000, 2))
    mix = rng.normal(size=(2, 8))
    z = np.tanh(xy / 10 - 1) @ mix + 0.01 * rng.normal(size=(3000, 8))  # a smooth code of the position
    est = PositionEstimator()
    losses = fit(est, z[:2500], xy[:2500], steps=1500)
    with torch.no_grad():
        err = np.linalg.norm(est(torch.tensor(z[2500:], dtype=torch.float32)).numpy() - xy[2500:], axis=-1)
    assert losses[-1] < 0.1 * losses[0] and np.median(err) < 0.5  # held out, in world units


def test_inverse_dynamics_triples_hold_the_first_latent_before_the_start():
    from mctd.visual.readouts import InverseDynamics

    z = np.arange(6, dtype=float)[:, None] * np.ones((1, 8))
    x = InverseDynamics.triples(z, stride=2)
    assert x.shape == (4, 24)
    assert x[:, 0].tolist() == [0, 0, 0, 1] and x[:, 8].tolist() == [0, 1, 2, 3] and x[:, 16].tolist() == [2, 3, 4, 5]
    a = InverseDynamics().act(z[0], z[1], z[2])
    assert a.shape == (2,) and np.abs(a).max() <= 1


def test_the_vae_command_refuses_an_unknown_maze_and_a_bad_step_count(tmp_path, capsys):
    from mctd.__main__ import main

    assert main(["vae", "--maze", "giant", "--out", str(tmp_path / "v")]) == 2
    assert "unknown visual maze 'giant'; valid choices: medium, large" in capsys.readouterr().err
    assert main(["vae", "--maze", "medium", "--steps", "0", "--out", str(tmp_path / "v")]) == 2
    assert "--steps must be >= 1, got 0" in capsys.readouterr().err and not (tmp_path / "v").exists()


def test_the_decoder_draws_on_the_empty_maze_and_the_encoder_sees_only_what_differs(renderer):
    background = torch.from_numpy(renderer.arrays["background"])
    vae = FrameVAE(TINY)
    vae.set_background(background)
    last = vae.decoder[-1]
    torch.nn.init.zeros_(last.weight), torch.nn.init.zeros_(last.bias)
    empty = vae.decode_frames(torch.zeros(2, 8))
    assert empty.shape == (2, 64, 64, 3)
    assert (empty.int() - background.int()).abs().max() <= 1  # a zero drawing is the maze itself
    # the encoder's input is frame - empty maze: the empty maze encodes as an all-zero image would
    first = vae.encoder[0]
    with torch.no_grad():
        mu_empty = vae.encode(background[None])[0]
        x = torch.cat([torch.zeros(1, 3, 64, 64), vae.coords], dim=1)
        mu_zero = vae.to_stats(vae.encoder(x)).chunk(2, dim=-1)[0]
    assert torch.allclose(mu_empty, mu_zero, atol=1e-6) and first.in_channels == 5
    plain = FrameVAE(VAEConfig(channels=(4, 8), coordinates=False, background_input=False, background_base=False))
    plain.set_background(background)
    assert plain.encoder[0].in_channels == 3 and plain.background.abs().max() == 0 and plain.background_logit.abs().max() == 0


def test_the_reconstructed_ball_is_found_where_the_frame_has_it(renderer):
    from mctd.visual.quality import ball_positions

    from mctd.tasks.pointmaze import PointMaze

    geometry = PointMaze("medium").geometry
    xy = np.array([geometry.ij_to_xy(c) for c in geometry.free_cells()[::4]]) + [0.3, -0.7]  # off cell centres
    found, count = ball_positions(renderer.render_batch(xy), renderer.arrays["background"], renderer.projection)
    assert (count > 0).all() and np.linalg.norm(found - xy, axis=-1).max() < 0.3
    empty, none = ball_positions(renderer.arrays["background"][None], renderer.arrays["background"], renderer.projection)
    assert none[0] == 0 and np.isnan(empty).all()
