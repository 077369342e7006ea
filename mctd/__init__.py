"""mctd: Monte Carlo Tree Diffusion (Yoon et al., ICML 2025), reproduced.

Importing the package sets two process-wide torch options that our CPU
timings depend on (see README, "Measured"): subnormal floats are flushed to
zero (without it a transformer forward swings between 4 ms and 800 ms on the
machines we measured), and matmul precision stays full fp32. Without torch
installed the package still imports: presets (`mctd.config`), tables and
episode stores need no torch; everything that trains or plans does.
"""
try:
    import torch
except ModuleNotFoundError:
    torch = None
else:
    torch.set_flush_denormal(True)

__version__ = "0.1.0"
