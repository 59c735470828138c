"""macc: multi-robot collective construction with cuboid blocks, from Python.

Every stage of the planner of the ``macc`` Rust workspace, over its library crates:

- ``load(path, world=None)`` and ``Structure.from_numpy(array, world=...)`` (published ``.npy``
  rows ``[1, length, rotation, x, y, z]``, or ``layout="heightmap"``), ``Structure.from_ron``;
- ``solve(structure, robots="auto", time_limit=60, rules="cuboid", ...)`` -> ``SolveResult``
  with the figures of the ``macc solve --json`` report, the plan (``.plan``, ``.to_json()``:
  the CLI's plan file), its abstract sequence and action dependency graph (``.adg``);
- ``high_level(structure, ...)`` and ``action_graph(structure, actions)``: the first stages
  alone;
- ``validate(structure, plan)`` -> ``Verdict``; ``view(structure, plan, path)`` writes the HTML
  viewer;
- ``batch(paths, jobs=..., progress=True)``: results as they finish, the GIL released,
  Ctrl-C stops it;
- ``mapf(map_path, scen_path, agents=k)`` and ``mapf_grid(rows, agents)``: plain MAPF with CBS.

Errors are ``MaccError`` subclasses (``ScenarioError``, ``PlanError``, ``PlanningError``,
``GraphError``, ``MapfError``, ``ViewError``, ``BatchError``) carrying the library's messages.
The rules and formats are those of the project's RULES.md.
"""

from ._macc import (
    ActionGraph,
    Batch,
    BatchError,
    GraphError,
    MaccError,
    MapfError,
    MapfResult,
    Plan,
    PlanError,
    PlanningError,
    ScenarioError,
    SolveResult,
    Structure,
    Verdict,
    ViewError,
    __version__,
    action_graph,
    batch,
    high_level,
    load,
    mapf,
    mapf_grid,
    solve,
    validate,
    view,
)

__all__ = [
    "ActionGraph",
    "Batch",
    "BatchError",
    "GraphError",
    "MaccError",
    "MapfError",
    "MapfResult",
    "Plan",
    "PlanError",
    "PlanningError",
    "ScenarioError",
    "SolveResult",
    "Structure",
    "Verdict",
    "ViewError",
    "__version__",
    "action_graph",
    "batch",
    "high_level",
    "load",
    "mapf",
    "mapf_grid",
    "solve",
    "validate",
    "view",
]
