"""Rewrite episode stores of key schema 1 as schema 2 (`mctd.eval.keys`), once (issue 41).

Schema 1 hashed the planner parameters that differed from a hand-kept list of neutral values (below,
as it stood when schema 2 replaced it). Schema 2 hashes every resolved parameter and the model's
weights. Each schema-1 record is rewritten with
- its parameters completed: a parameter the code has now but the record lacks ran at its neutral
  value (that is why it was neutral); a stored parameter the code no longer has is dropped when it
  sat at its neutral value (it could not have changed the episode), else the record is kept as it
  is (it already matched no sweep);
- the weights' identity of its checkpoint: the committed one under checkpoints/ (or another root
  given) whose training step is the record's; a record whose model is not there is kept as it is;
- its new key and hash, `schema: 2` and its old key as `key_v1`.
Failure classifications (`failures.jsonl`, keyed as the episode they re-ran) follow their
episode's new key. Files are rewritten atomically; a file already at schema 2 is left unchanged.

    python scripts/migrate_stores.py [STORE ...] [--roots checkpoints runs/candidates]
(default: every tracked episodes/failures store under figures/ and experiments/, but the cube
data-size runs' stores, whose models are not the committed ones at the same step: they stay schema 1)
"""
from __future__ import annotations

import argparse
import json
import subprocess
from collections import Counter
from functools import lru_cache
from pathlib import Path

from mctd.diffusion.checkpoint import weights_id
from mctd.eval.keys import SCHEMA, record_key, setting_hash
from mctd.io import atomic_path, commit
from mctd.planners.registry import default_params
from mctd.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
# Schema 1's neutral values (mctd.planners.registry, NEUTRAL_DEFAULTS and NEUTRAL_DEFAULTS_OF).
NEUTRAL_V1 = {"guidance_gradient": "network", "pyramid_slope": 1, "stop_on": "terminal", "eta": 0.0,
              "gradient_every": 1, "warp_threshold": None, "subplans": None, "object_wise": False,
              "hold_others": False, "legal_moves": False, "slide_step": None}
NEUTRAL_V1_OF = {m: {"sampling_steps": None} for m in ("mctd", "mctd_replanning", "parallel_mctd")}
IDENTITY = ("preset", "checkpoint_step", "performer", "performer_step")  # not planner parameters


@lru_cache(maxsize=None)
def parameter_names(method: str, task: str) -> frozenset:
    return frozenset(default_params(method, get_task(task)))


@lru_cache(maxsize=None)
def weights_of(preset: str, task: str, step: int, roots: tuple) -> str | None:
    for root in roots:
        d = Path(root) / preset / task
        if (d / "config.json").exists() and json.loads((d / "config.json").read_text())["step"] == step:
            return weights_id(d)
    return None


def migrate_record(rec: dict, roots: tuple) -> tuple[dict, str]:
    """(the schema-2 record, "migrated") or (the record unchanged, why not)."""
    if rec.get("schema") == SCHEMA:
        return rec, "already schema 2"
    method, task, params = rec["method"], rec["task"], dict(rec["params"])
    neutral = dict(NEUTRAL_V1, **NEUTRAL_V1_OF.get(method, {}))
    names = parameter_names(method, task)
    for name in names - set(params):
        if name not in neutral:
            return rec, f"lacks {name}, which had no neutral value"
        params[name] = neutral[name]
    for name in set(params) - names - set(IDENTITY):
        if name not in neutral or params[name] != neutral[name]:
            return rec, f"ran with {name}={params[name]!r}, a parameter the code no longer has"
        del params[name]
    weights = weights_of(params["preset"], task, params["checkpoint_step"], roots)
    if weights is None:
        return rec, f"no checkpoint {params['preset']}/{task} at step {params['checkpoint_step']}"
    params["weights"] = weights
    h = setting_hash(task, method, params)
    key = record_key(task, method, h, rec["task_id"], rec["seed"])
    return dict(rec, params=params, param_hash=h, key=key, key_v1=rec["key"], schema=SCHEMA), "migrated"


def write_lines(path: Path, records: list[dict]) -> None:
    tmp = atomic_path(path)
    try:
        tmp.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in records))
        commit(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def read_lines(path: Path) -> list[dict]:
    out = []
    for line in Path(path).read_text().splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            pass  # a line torn by a kill
    return out


def migrate_store(path: Path, roots: tuple, records: list[dict] | None = None) -> tuple[Counter, dict]:
    """Rewrite one episode store (its `records`, read here if not given); returns (outcome counts,
    old key -> new key)."""
    outcomes, mapping, seen, out = Counter(), {}, set(), []
    for rec in read_lines(path) if records is None else records:
        new, why = migrate_record(rec, roots)
        if new["key"] in seen:
            outcomes["duplicate after migration (dropped)"] += 1
            continue
        seen.add(new["key"])
        outcomes[why.split(",")[0] if why.startswith("no checkpoint") else why] += 1
        if why == "migrated":
            mapping[rec["key"]] = new["key"]
        out.append(new)
    if outcomes.get("migrated") or outcomes.get("duplicate after migration (dropped)"):
        write_lines(path, out)
    return outcomes, mapping


def migrate_failures(path: Path, mapping: dict) -> int:
    records = read_lines(path)
    moved = [dict(r, key=mapping[r["key"]], key_v1=r["key"]) if r["key"] in mapping else r for r in records]
    if moved != records:
        write_lines(path, moved)
    return sum(r["key"] in mapping for r in records)


def tracked_stores() -> list[Path]:
    files = subprocess.run(["git", "ls-files", "*.jsonl"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    return [ROOT / f for f in files if not f.endswith("train_log.jsonl") and not (ROOT / f).is_symlink()
            and not Path(f).name.startswith("datasize_")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("stores", nargs="*", type=Path)
    ap.add_argument("--roots", nargs="+", default=[str(ROOT / "checkpoints"), str(ROOT / "runs" / "candidates")])
    a = ap.parse_args()
    stores = [p.resolve() for p in a.stores] or tracked_stores()
    failures = [p for p in stores if p.name == "failures.jsonl"]
    mapping = {}
    for path in [p for p in stores if p.name != "failures.jsonl"]:
        records = read_lines(path)
        if records and "method" not in records[0]:
            continue  # not an episode store
        outcomes, moved = migrate_store(path, tuple(a.roots), records)
        mapping.update(moved)
        print(f"{path.relative_to(ROOT)}: {dict(outcomes)}")
    for path in failures:
        print(f"{path.relative_to(ROOT)}: {migrate_failures(path, mapping)} classifications re-keyed")


if __name__ == "__main__":
    main()
