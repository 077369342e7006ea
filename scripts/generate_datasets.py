"""Generate (or resume) the offline OGBench point-maze datasets into the cache directory.

Usage: python scripts/generate_datasets.py medium large giant [--dataset navigate|stitch] [--root DIR]
"""
import argparse

from mctd.tasks import pointmaze_data as data

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("mazes", nargs="+")
parser.add_argument("--dataset", default="navigate")
parser.add_argument("--root", default=None)
args = parser.parse_args()
for maze in args.mazes:
    for split in ("train", "val"):
        print(data.generate(data.recipe(maze, args.dataset, split=split), args.root), flush=True)
