"""Notebook 03 in small mode: the whole visual-maze path (perception models, planners on latents,
Table 3, the figures) with tiny numbers, as `papermill ... -p small true` runs it (issue 37: < 3 minutes)."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def test_notebook_03_runs_in_small_mode(tmp_path):
    out = tmp_path / "03_small.ipynb"
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "papermill", "--cwd", "notebooks", "notebooks/03_visual_maze.ipynb", str(out),
                    "-p", "small", "true", "-p", "out_dir", str(tmp_path / "figures"), "--log-level", "WARNING"],
                   cwd=REPO, check=True, env=dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl")))
    assert time.perf_counter() - t0 < 180
    rows = (tmp_path / "figures" / "table3_visual.csv").read_text().splitlines()
    ours = [r for r in rows if r.endswith(",ours") and ",success," in r]
    assert len(ours) == 6  # every Table 3 column played its one small episode
    failed = sum(r.endswith(",ours") and ",success,0.0," in r for r in rows)
    split = (tmp_path / "figures" / "table3_visual_failures.csv").read_text().splitlines()[1:]
    assert len(split) == 2 * failed   # each column with a failed episode: plan reached the goal or not
    import csv
    classes = list(csv.DictReader((tmp_path / "figures" / "table3_visual_failure_classes.csv").open()))
    shares = {}
    from mctd.eval.failures import FAILURE_CLASSES
    for r in classes:  # section 01's four classes per column with a reproduced failure, their shares summing to 1
        if r["metric"] in FAILURE_CLASSES:
            shares.setdefault(r["method"], []).append(float(r["mean"]))
    assert shares and len(shares) <= failed and all(len(v) == 4 and abs(sum(v) - 1) < 1e-9 for v in shares.values())
    planners = list(csv.DictReader((tmp_path / "figures" / "visual_planners_medium.csv").open()))
    # the held-out data's steps, then both planning models' one-pass plans, 5 measures each
    assert [r["method"] for r in planners[::5]] == ["held-out data", "Diffusion Forcing", "Diffuser"]
    assert all(r["n"] == "2" for r in planners) and float(planners[0]["mean"]) > 0
    for name in ("visual_models_medium.csv", "reconstructions_medium.png", "plans_medium.png", "frames_medium.png"):
        assert (tmp_path / "figures" / name).exists(), name
    cells = json.loads(out.read_text())["cells"]
    assert not any(o.get("output_type") == "error" for c in cells for o in c.get("outputs", []))
