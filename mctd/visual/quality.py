"""Is the ball in the VAE's reconstructions? (issue: a 2-4 pixel ball is cheap for a pixel loss to drop.)

A reconstruction "shows the ball" where some pixels differ from the empty maze by more than
`threshold` (of 255); the ball's reconstructed position is the centroid of those pixels, weighted
by how much they differ, mapped back to world units through the camera's projection. Both the
renderer's background and its projection come from the frames' renderer (`BallCompositor`).
"""
from __future__ import annotations

import numpy as np
import torch

BALL_THRESHOLD = 24.0  # |reconstruction - background| (of 255, largest channel) counted as ball


def ball_positions(frames: np.ndarray, background: np.ndarray, projection, threshold: float = BALL_THRESHOLD):
    """(world positions (N, 2), NaN where no pixel passes `threshold`; pixels passing (N,)) of uint8 frames."""
    diff = np.abs(frames.astype(np.float32) - background.astype(np.float32)[None]).max(-1)  # (N, H, W)
    weight = np.where(diff > threshold, diff, 0.0)
    count = (weight > 0).sum((1, 2))
    rows, cols = np.mgrid[:diff.shape[1], :diff.shape[2]] + 0.5  # pixel centres
    total = weight.sum((1, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        pixel = np.stack([(weight * cols).sum((1, 2)) / total, (weight * rows).sum((1, 2)) / total], -1)
    return projection.world(pixel), count


def reconstruction_report(vae, renderer, positions: np.ndarray, batch: int = 1024) -> dict:
    """How the VAE reconstructs frames at `positions` (N, 2) from their latent means: the fraction
    showing a ball, the reconstructed ball's distance from the true position (world units) where
    shown, and the mean absolute pixel error (of 255)."""
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    found, errors, mae = [], [], []
    with torch.no_grad():
        for i in range(0, len(positions), batch):
            frames = renderer.render_batch(positions[i:i + batch])
            recon = vae.decode_frames(vae.encode(torch.from_numpy(frames))[0]).numpy()
            xy, count = ball_positions(recon, renderer.arrays["background"], renderer.projection)
            found.append(count > 0)
            errors.append(np.linalg.norm(xy - positions[i:i + batch], axis=-1))
            mae.append(np.abs(recon.astype(np.float32) - frames.astype(np.float32)).mean((1, 2, 3)))
    found, errors, mae = np.concatenate(found), np.concatenate(errors), np.concatenate(mae)
    shown = errors[found]
    return dict(frames=len(positions), ball_shown=float(found.mean()),
                ball_error_median=float(np.median(shown)) if len(shown) else float("nan"),
                ball_error_p95=float(np.percentile(shown, 95)) if len(shown) else float("nan"),
                pixel_mae=float(mae.mean()))
