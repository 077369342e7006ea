"""scripts/train_cpu_models.sh retrains every committed checkpoint from scratch, in an order that works."""
import re
import subprocess
from pathlib import Path

from mctd.config import load_preset

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "train_cpu_models.sh"


def stages() -> list[tuple[str, str]]:
    """(preset, task) of each `stage` the script runs, in order (loops unrolled as bash would)."""
    out = subprocess.run(["bash", "-c", f'stage() {{ echo "$1 $2"; }}; source <(sed -n "/^# The Diffusion/,$ p" {SCRIPT})'],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    return [tuple(line.split()) for line in out.splitlines() if line and not line.startswith("models in")]


def test_every_committed_checkpoint_has_a_stage():
    committed = subprocess.run(["git", "ls-files", "checkpoints/*/*/config.json"], capture_output=True, text=True,
                               cwd=REPO, check=True).stdout.split()
    wanted = {tuple(Path(p).parts[1:3]) for p in committed}
    assert wanted and wanted <= set(stages()), sorted(wanted - set(stages()))


def test_each_stage_starts_from_a_stage_run_before_it():
    done = []
    for preset, task in stages():
        source = load_preset(preset).train.init_from
        assert source is None or (source, task) in done, f"{preset} {task} starts from {source}, not run before it"
        done.append((preset, task))
    assert len(done) == len(set(done))  # no stage twice
    assert re.search(r"cpu_unet_low_lr_ema_snr100 pointmaze-giant --stop-at 80454", SCRIPT.read_text())
