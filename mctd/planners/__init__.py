"""Planners behind one interface (`Planner.plan`): MCTD and the baselines."""
