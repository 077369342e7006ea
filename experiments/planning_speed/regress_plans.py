"""Seeded plans of MCTD in 18 configurations (point maze and cubes, sequential and parallel, both stop rules,
object-wise with held objects and legal moves), pickled: run before and after a change to the search and
compare (plans, NFE, searches, values). python experiments/planning_speed/regress_plans.py OUT.pkl"""
import sys, pickle, numpy as np, torch
torch.set_num_threads(1)
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import build_planner
from mctd.performer.cube_task import attach_performer
out = {}
cases = [("pointmaze-medium", "mctd", {}), ("pointmaze-medium", "parallel_mctd", {"eta": 1.0, "gradient_every": 10}),
         ("pointmaze-medium", "mctd", {"stop_on": "terminal", "subplans": None, "eta": 1.0}),
         ("pointmaze-large", "mctd", {"eta": 1.0, "max_search": 60}),
         ("cube-double", "mctd_replanning", {}), ("cube-double", "mctd", {"hold_others": False, "legal_moves": False, "max_search": 40})]
for task_name, method, over in cases:
    model, task = load_model_and_task("cpu" if not task_name.startswith("cube") else "cube_cpu", task_name)
    planner, _, _ = build_planner(method, model, task, over)
    for tid in (1, 2, 3):
        start, goal = task.task_start_goal(tid) if hasattr(task, "task_start_goal") else (None, None)
        if start is None:
            env = task.make_env(); obs, goal = task.reset(env, tid, 0); env.close()
        else:
            obs = np.concatenate([start, np.zeros(len(start))])
        res = planner.plan(task, obs, goal, torch.Generator().manual_seed(tid))
        out[(task_name, method, str(over), tid)] = (res.plan, res.nfe, res.searches, res.value)
        print(task_name, method, over, tid, res.nfe, res.searches, round(float(res.value), 4), flush=True)
pickle.dump(out, open(sys.argv[1], "wb"))
