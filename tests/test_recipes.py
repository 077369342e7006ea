"""scripts/train_cpu_models.sh retrains every committed checkpoint from scratch, in an order that works."""
import json
import re
import subprocess
from pathlib import Path

from mctd.config import canonical_preset_names, load_preset, preset_lineage

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "train_cpu_models.sh"


def stages() -> list[tuple[str, str]]:
    """(preset, task) of each `stage` (`performer`: performer_<recipe>, cube-<cubes>; `ant_performer`:
    performer_<recipe>, antmaze-<maze>; `visual`: visual_<recipe>, pointmaze-<maze>) the script
    runs, in order (loops unrolled as bash would)."""
    stubs = ('stage() { echo "$1 $2"; }; performer() { echo "performer_$1 cube-$2"; }; expert() { echo "ant_expert -"; }; '
             'visual() { echo "visual_$1 pointmaze-$2"; }; ant_performer() { echo "performer_$1 antmaze-$2"; }')
    out = subprocess.run(["bash", "-c", f'{stubs}; source <(sed -n "/^# The Diffusion/,$ p" {SCRIPT})'],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    return [tuple(line.split()) for line in out.splitlines() if line and not line.startswith("models in")]


def test_every_committed_checkpoint_has_a_stage():
    committed = subprocess.run(["git", "ls-files", "checkpoints/*/*/config.json"], capture_output=True, text=True,
                               cwd=REPO, check=True).stdout.split()
    wanted = {tuple(Path(p).parts[1:3]) for p in committed}
    assert wanted and wanted <= set(stages()), sorted(wanted - set(stages()))
    assert (REPO / "checkpoints" / "ant_expert" / "actor.safetensors").exists() and ("ant_expert", "-") in stages()


def test_each_stage_starts_from_a_stage_run_before_it():
    done = []
    for preset, task in stages():
        if preset.startswith(("performer_", "visual_")) or preset == "ant_expert":  # trained from scratch, no preset
            done.append((preset, task))
            continue
        source = load_preset(preset).train.init_from
        assert source is None or (source, task) in done, f"{preset} {task} starts from {source}, not run before it"
        done.append((preset, task))
    assert len(done) == len(set(done))  # no stage twice


def test_each_committed_checkpoint_is_its_canonical_presets_whole_recipe():
    """`make models` needs no flag: every stage's preset (and each base it inherits) is canonical,
    and its recipe's last step on that task is the committed checkpoint's step."""
    assert not re.search(r"^stage .*--", SCRIPT.read_text(), re.M)  # no stage takes extra arguments
    canonical = canonical_preset_names()
    for preset, task in stages():
        if preset.startswith(("performer_", "visual_")) or preset == "ant_expert":
            continue
        assert set(preset_lineage(preset)) <= set(canonical), (preset, preset_lineage(preset))
        config = REPO / "checkpoints" / preset / task / "config.json"
        if config.exists():
            assert json.loads(config.read_text())["step"] == load_preset(preset).train.last_step(task), (preset, task)
