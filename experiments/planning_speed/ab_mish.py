"""A/B in one run: the giant U-Net forward with torch.nn.Mish against ours (issue 40). python experiments/planning_speed/ab_mish.py"""
import torch
from torch import nn
from mctd.eval.cells import load_model_and_task
from mctd.eval.profile import forward_efficiency
import mctd.diffusion.unet as unet
torch.set_num_threads(1)
model, _ = load_model_and_task("cpu", "pointmaze-giant")
def swap(to):
    for m in model.net.modules():
        for n, c in m.named_children():
            if isinstance(c, (nn.Mish, unet.Mish)): setattr(m, n, to())
for rep in range(3):
    for name, cls in (("torch.nn.Mish", nn.Mish), ("mctd.diffusion.unet.Mish", unet.Mish)):
        swap(cls)
        r = forward_efficiency(model, 50)
        print(f"repeat {rep}: {name:<26} giant U-Net forward, batch 50: {r['forward_ms']:.1f} ms, {100*r['efficiency']:.0f}% of its layers' matmul rate")
