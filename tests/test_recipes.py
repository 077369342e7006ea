"""scripts/train_cpu_models.sh retrains every committed checkpoint from scratch, in an order that works."""
import re
import subprocess
from pathlib import Path

from mctd.config import load_preset

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "train_cpu_models.sh"


def stages() -> list[tuple[str, str]]:
    """(preset, task) of each `stage` (and `performer`: performer_<recipe>, cube-<cubes>) the script
    runs, in order (loops unrolled as bash would)."""
    stubs = 'stage() { echo "$1 $2"; }; performer() { echo "performer_$1 cube-$2"; }'
    out = subprocess.run(["bash", "-c", f'{stubs}; source <(sed -n "/^# The Diffusion/,$ p" {SCRIPT})'],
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
        if preset.startswith("performer_"):   # cube performers: trained from scratch, no preset
            done.append((preset, task))
            continue
        source = load_preset(preset).train.init_from
        assert source is None or (source, task) in done, f"{preset} {task} starts from {source}, not run before it"
        done.append((preset, task))
    assert len(done) == len(set(done))  # no stage twice
    assert re.search(r"cpu_unet_low_lr_ema_snr100 pointmaze-giant --stop-at 80454", SCRIPT.read_text())
