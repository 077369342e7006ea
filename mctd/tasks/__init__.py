"""Tasks: environments, datasets, guidance, plan evaluation and the performer that executes plans.

Planners only see the `Task` interface in `base.py`; `get_task(name)` builds one by name.
"""
from mctd.errors import choice
from mctd.tasks.base import Task

TASKS = ("pointmaze-medium", "pointmaze-large", "pointmaze-giant",
         "pointmaze-medium-stitch", "pointmaze-large-stitch")


def get_task(name: str, **kwargs) -> Task:
    """Build the task called `name` (one of TASKS); kwargs go to its constructor."""
    if name not in TASKS:
        raise choice("task", name, TASKS)
    from mctd.tasks.pointmaze import PointMaze

    maze, _, dataset = name.partition("-")[2].partition("-")
    return PointMaze(maze=maze, dataset=dataset or "navigate", **kwargs)
