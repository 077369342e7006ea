"""Rebuild every table and figure into runs/ and compare with the committed figures/ (`make figures`).

Each notebook runs as `make figures` always ran it but without `publish`: into runs/<notebook>/,
whose episode stores are seeded from the committed ones, so nothing tracked is written and `git
status` stays clean. Then one line per table: "identical", or the cells that differ (old -> new),
and the machine that rebuilt them. Publishing into figures/ is `make publish`.

    python scripts/verify_figures.py [NOTEBOOK ...] [--run-missing] [-- -p executor ray ...]
(default: every notebook; papermill parameters after `--` go to the notebooks that run sweeps, those
with an `executor` parameter)
Exit status 1 when some table differs (the report says which), 2 for an unknown notebook.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from mctd.eval.compare import compare_folders, report_lines
from mctd.eval.provenance import machine

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9]*.ipynb"))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", default=NOTEBOOKS, metavar="NOTEBOOK")
    ap.add_argument("--run-missing", action="store_true", help="also run the episodes the tables lack (hours)")
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    a, sweep_flags = ap.parse_args(argv[:cut]), argv[cut + 1:]
    for name in a.notebooks:
        if name not in NOTEBOOKS:
            print(f"error: unknown notebook {name!r}; valid choices: {', '.join(NOTEBOOKS)}", file=sys.stderr)
            return 2
    differs = False
    print(f"rebuilding into runs/ on {machine()}")
    for name in a.notebooks:
        out = ROOT / "runs" / name
        shutil.rmtree(out, ignore_errors=True)  # a stale earlier run must not pass for this one
        cmd = [sys.executable, "-m", "papermill", "--cwd", "notebooks", f"notebooks/{name}.ipynb",
               f"runs/{name}.ipynb", "-p", "run_missing", str(a.run_missing).lower(), "--log-level", "WARNING"]
        if '"executor = ' in (ROOT / "notebooks" / f"{name}.ipynb").read_text():
            cmd += sweep_flags
        print(f"== {name}", flush=True)
        done = subprocess.run(cmd, cwd=ROOT)
        if done.returncode:
            print(f"{name}: the notebook failed (exit {done.returncode}); its executed copy: runs/{name}.ipynb")
            differs = True
            continue
        results = compare_folders(ROOT / "figures" / name, out)
        differs |= any(r["identical"] is False for r in results)  # None: shown as committed
        print("\n".join(report_lines(results)), flush=True)
    print("every rebuilt table identical to figures/" if not differs else
          "some tables differ from figures/ (above); `make publish` writes the rebuilt ones")
    return int(differs)


if __name__ == "__main__":
    sys.exit(main())
