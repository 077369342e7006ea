"""Test helpers shared by several test files."""


class ScriptedTask:
    """Wraps a task so its plan evaluator returns scripted scores and records the plans it saw."""

    def __init__(self, task, scores):
        self._task, self._scores, self.seen = task, iter(scores), []

    def __getattr__(self, name):
        return getattr(self._task, name)

    def evaluate_plan(self, plan, start, goal):
        self.seen.append(plan)
        return next(self._scores)
