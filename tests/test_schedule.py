import math

import pytest
import torch

from mctd.diffusion.schedule import NoiseSchedule, make_betas
from mctd.errors import ConfigError


def test_linear_betas_match_closed_form():
    betas = make_betas("linear", 1000)
    assert betas[0].item() == pytest.approx(1e-4)
    assert betas[-1].item() == pytest.approx(0.02)
    s = NoiseSchedule("linear", 1000, 50)
    # prod_{i <= 499} (1 - beta_i) = exp(-sum beta - sum beta^2 / 2 - ...) = 0.078587 for betas 1e-4 .. 0.02
    assert s.alpha_bar(torch.tensor(499)).item() == pytest.approx(0.078587, rel=1e-4)
    assert s.alpha_bar(torch.tensor(-1)).item() == 1.0


def test_cosine_alpha_bar_matches_closed_form():
    s = NoiseSchedule("cosine", 1000, 50)
    f = lambda t: math.cos((t / 1000 + 0.008) / 1.008 * math.pi / 2) ** 2  # noqa: E731
    for t in (0, 250, 500, 900):
        assert s.alpha_bar(torch.tensor(t)).item() == pytest.approx(f(t + 1) / f(0), rel=1e-4)


def test_unknown_schedule_names_choices():
    with pytest.raises(ConfigError, match="linear, cosine"):
        make_betas("quadratic", 10)


def test_sampling_index_maps_to_release_steps():
    s = NoiseSchedule("linear", 1000, 50)
    assert s.step_of(torch.tensor(0)).item() == -1
    assert s.step_of(torch.tensor(50)).item() == 999
    assert s.step_of(torch.tensor(25)).item() == 499


def test_ddim_eta0_with_true_x0_recovers_forward_sample():
    s = NoiseSchedule("linear", 1000, 50)
    x0, eps = torch.randn(4, 3, 6), torch.randn(4, 3, 6)
    t, u = torch.full((4, 3), 700), torch.full((4, 3), 300)
    x_t = s.q_sample(x0, t, eps)
    # With the true x0 and eps, DDIM (eta 0) lands exactly on the forward sample at step u.
    assert torch.allclose(s.ddim_step(x_t, x0, eps, t, u), s.q_sample(x0, u, eps), atol=1e-5)
    # Stepping to -1 returns x0; a token whose step does not change stays as it is.
    assert torch.allclose(s.ddim_step(x_t, x0, eps, t, torch.full((4, 3), -1)), x0, atol=1e-6)
    assert torch.equal(s.ddim_step(x_t, x0, eps, t, t), x_t)


def test_ddim_level_skipping_equals_two_steps_for_exact_denoiser():
    s = NoiseSchedule("linear", 1000, 50)
    x0, eps = torch.randn(2, 5, 4), torch.randn(2, 5, 4)
    a, b, c = (torch.full((2, 5), v) for v in (900, 500, 100))
    x_a = s.q_sample(x0, a, eps)
    x_b = s.ddim_step(x_a, x0, eps, a, b)
    two = s.ddim_step(x_b, x0, s.eps_from_x0(x_b, x0, b), b, c)
    one = s.ddim_step(x_a, x0, eps, a, c)
    assert torch.allclose(one, two, atol=1e-5)


def test_ddim_eta1_adds_noise_of_ddpm_variance():
    s = NoiseSchedule("linear", 1000, 50)
    n = 20000
    x0, eps = torch.zeros(n, 1, 1), torch.zeros(n, 1, 1)
    t, u = torch.full((n, 1), 600), torch.full((n, 1), 400)
    out = s.ddim_step(torch.zeros(n, 1, 1), x0, eps, t, u, eta=1.0, generator=torch.Generator().manual_seed(0))
    at, au = s.alpha_bar(torch.tensor(600)), s.alpha_bar(torch.tensor(400))
    sigma2 = (1 - au) / (1 - at) * (1 - at / au)
    assert out.var().item() == pytest.approx(sigma2.item(), rel=0.05)


def test_eps_x0_round_trip():
    s = NoiseSchedule("cosine", 1000, 50)
    x0, eps, t = torch.randn(3, 4, 2), torch.randn(3, 4, 2), torch.randint(0, 999, (3, 4))
    x_t = s.q_sample(x0, t, eps)
    assert torch.allclose(s.eps_from_x0(x_t, x0, t), eps, atol=1e-3)
    assert torch.allclose(s.x0_from_eps(x_t, eps, t), x0, atol=1e-3)
