"""Methods by name: the planner, its parameters and its open-loop horizon (paper Sec. 5.1).

Defaults are the paper's: Diffusion Forcing replans every 50 steps at guidance 3 (medium) or 2;
MCTD plans once (open loop = the whole episode); MCTD-Replanning replans every 50 steps. The tree
planners (`mctd`, `mctd_replanning`, `parallel_mctd`) default to the paper's MCTD as its release
runs it, Table 1's MCTD row: 500 searches, DDIM eta 0, S = 5 subplans (the tree's depth, Sec. 3.1),
and the search stops at the first *simulation* that reaches the goal. Other configurations are the
named settings of MCTD_SETTINGS, which tables and the CLI name instead of repeating their knobs.
"""
from __future__ import annotations

from mctd.config import model_preset_for, preset_lineage, preset_names
from mctd.errors import ConfigError, choice
from mctd.planners.diffuser import RANDOM_SEARCH_SCALES, Diffuser
from mctd.planners.diffusion_forcing import DiffusionForcing
from mctd.planners.greedy import GreedySearch
from mctd.planners.mctd import ANT_GUIDANCE, CUBE_GUIDANCE, GIANT_GUIDANCE, MCTD, PAPER_SUBPLANS, POINTMAZE_GUIDANCE
from mctd.planners.rows import depth_overrides

METHODS = ("diffusion_forcing", "mctd", "mctd_replanning", "parallel_mctd", "greedy", "diffuser",
           "diffuser_replanning", "diffuser_random_search", "diffuser_inpainting", "diffuser_inpainting_replanning")
LABELS = {"diffusion_forcing": "Diffusion Forcing", "mctd": "MCTD", "mctd_replanning": "MCTD-Replanning",
          "parallel_mctd": "P-MCTD", "greedy": "Greedy search", "diffuser": "Diffuser",
          "diffuser_replanning": "Diffuser-Replanning", "diffuser_random_search": "Diffuser-Random Search",
          "diffuser_inpainting": "Diffuser (goal inpainting)",
          "diffuser_inpainting_replanning": "Diffuser-Replanning (goal inpainting)"}
# Diffuser-Random Search samples per plan, matched to MCTD's denoising budget: MCTD spent a mean
# 996 (medium) / 2168 (large) NFE per episode (figures/01_maze/table1_pointmaze_cost.md); 40 samples x 50
# sampling steps (diffuser_cpu) = 2000 NFE.
RANDOM_SEARCH_SAMPLES = 40
PARALLEL_SELECTIONS = 25  # P-MCTD selections per round (Fast-MCTD: up to 200 on a GPU; CPU batching gains less)
REPLAN_HORIZON = 50
# Named settings of the tree planners, as overrides of their (paper's) defaults:
# - algorithm1: Algorithm 1 as printed stops at a fully denoised node, and the model's own rows per
#   expansion (20: depth 3 on the sparse cpu transformer's 60 rows); the base of 04's and 05's
#   stored episodes before they move to the paper's configuration.
# - tuned: ours, DDIM eta 1 (fresh noise at every step; 05_ablations "ddim_eta").
# - fast: Fast-MCTD (Yoon et al.'s follow-up) = parallel selection (`parallel_mctd`) + tuned + the
#   guidance gradient reused for 10 DDIM steps (experiments/fast_mctd).
MCTD_SETTINGS = {"paper": {}, "algorithm1": {"stop_on": "terminal", "subplans": None}, "tuned": {"eta": 1.0},
                 "fast": {"eta": 1.0, "gradient_every": 10}}
TREE_METHODS = ("mctd", "mctd_replanning", "parallel_mctd")


def setting_overrides(name: str | None, methods: list[str], overrides: dict | None = None) -> dict:
    """{method: overrides} with the named setting `name` (MCTD_SETTINGS) under each tree method's own
    `overrides` (an explicit parameter wins); None: `overrides` as given."""
    overrides = dict(overrides or {})
    if name is None:
        return overrides
    if name not in MCTD_SETTINGS:
        raise choice("MCTD setting", name, MCTD_SETTINGS)
    tree = [m for m in methods if m in TREE_METHODS]
    if not tree:
        raise ConfigError(f"--setting {name} is for the tree planners ({', '.join(TREE_METHODS)}); "
                          f"none of {', '.join(methods)} is one")
    return {**overrides, **{m: dict(MCTD_SETTINGS[name], **overrides.get(m, {})) for m in tree}}


def model_preset(method: str, preset: str, task: str | None = None) -> str:
    """The denoiser preset a method plans `task` with.

    Diffuser methods use the U-Net twin of the *named* `preset`: diffuser_<p> for the nearest p in
    its lineage (itself, its base, ...) that has one, so a variant of `cpu` (e.g. cpu_clean_context)
    is compared with diffuser_cpu; else diffuser_<preset>. Other methods use `preset`. With `task`,
    the chosen preset's own `tasks:` mapping is applied (`mctd.config.model_preset_for`); without
    it, the unmapped name.
    """
    name = preset
    if method.startswith("diffuser") and not preset.startswith("diffuser_"):
        names = preset_names()
        name = next((f"diffuser_{p}" for p in preset_lineage(preset) if f"diffuser_{p}" in names), f"diffuser_{preset}")
    return name if task is None else model_preset_for(name, task)


def default_params(method: str, task) -> dict:
    if method not in METHODS:
        raise choice("method", method, METHODS)
    if method.startswith("diffuser"):
        replan = method.endswith("replanning")
        return dict(guidance_scale=0.1, samples=RANDOM_SEARCH_SAMPLES if method == "diffuser_random_search" else 1,
                    scale_set=list(RANDOM_SEARCH_SCALES) if method == "diffuser_random_search" else None,
                    goal_inpainting="inpainting" in method, eta=1.0, sampling_steps=None, guidance_gradient="network",
                    goal_frame="kept" if method == "diffuser_inpainting_replanning" else "last",
                    open_loop_horizon=REPLAN_HORIZON if replan else task.episode_steps)
    maze = getattr(task, "maze", None)     # point mazes; cubes have objects to guide one at a time
    if method == "diffusion_forcing":
        return dict(guidance_scale=3.0 if maze == "medium" else 2.0, schedule="pyramid", pyramid_slope=None,
                    guidance_gradient="network", eta=0.0, open_loop_horizon=REPLAN_HORIZON)
    scales = (CUBE_GUIDANCE if task.guidance_objects else ANT_GUIDANCE if getattr(task, "agent", None) == "ant"
              else GIANT_GUIDANCE if maze == "giant" else POINTMAZE_GUIDANCE)
    if method == "greedy":
        return dict(children=5, guidance_scales=list(scales), partial_denoising_steps=None, subplans=PAPER_SUBPLANS,
                    jumpy_interval=10,
                    eta=0.0, schedule="pyramid", pyramid_slope=None, guidance_gradient="network",
                    open_loop_horizon=task.episode_steps)
    return dict(guidance_scales=list(scales), partial_denoising_steps=None, subplans=PAPER_SUBPLANS, jumpy_interval=10,
                max_search=500, uct_weight=2 ** 0.5, backup="max", schedule="pyramid", pyramid_slope=None, early_stop=True,
                stop_on="simulation", eta=0.0,
                parallel_selections=PARALLEL_SELECTIONS if method == "parallel_mctd" else 1, guidance_gradient="network",
                gradient_every=1, sampling_steps=None, warp_threshold=None, slide_step=None,
                object_wise=task.guidance_objects > 0, hold_others=task.guidance_objects > 1,
                legal_moves=task.guidance_objects > 1,
                open_loop_horizon=REPLAN_HORIZON if method == "mctd_replanning" else task.episode_steps)


# The type of each parameter that may be None (None = "the model's" or "the task's" value, or, for
# subplans, "the rows per expansion set the depth").
OPTIONAL_TYPES = {"partial_denoising_steps": int, "subplans": int, "pyramid_slope": int, "sampling_steps": int,
                  "warp_threshold": float, "slide_step": float, "scale_set": list}


def checked_value(method: str, key: str, value, default):
    """`value`, unchanged (stored episode keys hash it as given), if it has the type of parameter
    `key` (an int passes for a float, a tuple for a list), else a ConfigError naming both."""
    want = OPTIONAL_TYPES.get(key, list) if default is None else type(default)
    if value is None and (default is None or key in OPTIONAL_TYPES):
        return value
    numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
    if (want is float and numeric) or (want is list and isinstance(value, tuple)) or type(value) is want:
        return value
    raise ConfigError(f"{method} parameter {key} must be {'an' if want is int else 'a'} {want.__name__}"
                      f"{' or None' if default is None or key in OPTIONAL_TYPES else ''}, got {value!r}")


def build_planner(method: str, model, task, overrides: dict | None = None):
    """Return (planner, open_loop_horizon, full parameter dict) for `method` on `task`; an unknown
    parameter or a value of the wrong type is a ConfigError naming it."""
    params = default_params(method, task)
    for key, value in (overrides or {}).items():
        if key not in params:
            raise choice(f"{method} parameter", key, params)
        params[key] = checked_value(method, key, value, params[key])
    params.update({k: v for k, v in depth_overrides(overrides or {}).items() if k == "subplans"})
    horizon = int(params["open_loop_horizon"])
    if horizon < 1:
        raise ConfigError(f"open_loop_horizon must be >= 1, got {horizon}")
    kwargs = {k: v for k, v in params.items() if k != "open_loop_horizon"}
    cls = {"diffusion_forcing": DiffusionForcing, "greedy": GreedySearch}.get(
        method, Diffuser if method.startswith("diffuser") else MCTD)
    planner = cls(model, **kwargs)
    for key in ("pyramid_slope", "partial_denoising_steps"):  # None = the model's: report what ran
        if key in params:
            params[key] = getattr(planner, key)
    if params.get("subplans") is not None:  # reported as the partial_denoising_steps it resolved to
        params["subplans"] = None
    return planner, horizon, params
