"""One module per notebook section: the orchestration a notebook calls (run, resume, tabulate, draw),
built on the evaluation primitives of `mctd.eval` (episodes, stores, sweeps, tables, figures).

foundation, gate: 00_denoiser · maze: 01_maze · scaling, benchmark: 04_scaling · ablations: 05_ablations
"""
