"""Evaluation: sample-quality gates, episode runners, result stores, tables and figures."""
