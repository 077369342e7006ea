"""What both probes share: `MAZE TASK_ID SEED [KEY=VALUE ...]` -> one MCTD episode at our configuration
(DDIM eta 1, the release's stop; KEY=VALUE planner overrides on top) re-run with its tree and plans kept."""
import sys

from mctd.eval.episodes import run_episode
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import build_planner, model_preset


def probe_episode(argv=None):
    """(task, episode) for the command line's maze, task id, seed and overrides."""
    argv = sys.argv[1:] if argv is None else argv
    maze, task_id, seed = argv[0], int(argv[1]), int(argv[2])
    over = dict(eta=1.0, stop_on="simulation")
    for kv in argv[3:]:
        k, v = kv.split("=")
        over[k] = eval(v)  # a probe's own command line: numbers and lists
    name = f"pointmaze-{maze}"
    model, task = load_model_and_task(model_preset("mctd", "cpu", name), name)
    planner, horizon, _ = build_planner("mctd", model, task, over)
    return task, run_episode(task, planner, task_id, seed, horizon, keep_trajectory=True)
