"""Type stubs of the extension module ``macc._macc`` (re-exported by ``macc``)."""

import os
import pathlib
from typing import Any, Callable, Dict, Iterator, List, Literal, Optional, Sequence, Tuple, Union

__version__: str

PathLike = Union[str, "os.PathLike[str]"]
World = Union[Tuple[int, int, int], str]
"""A world size: ``(x, y, z)`` or ``"XxYxZ"``."""
Robots = Union[int, Literal["auto"]]
Rules = Literal["cuboid", "macc2020"]
Heuristic = Literal["staircase", "paper", "zero", "pose-staircase"]
Status = Literal["solved", "infeasible", "timeout", "out_of_memory", "error"]
BlockDict = Dict[str, Any]
"""``{"length": L, "rotation": r, "at": (x, y, z)}``."""
ActionDict = Dict[str, Any]
"""``{"action": "add" | "remove", "length": L, "rotation": r, "at": (x, y, z)}``."""
PlanLike = Union["Plan", str, "os.PathLike[str]", Dict[str, Any]]
"""A ``Plan``, plan JSON text or dict, or the path of a ``.json``/``.ron`` plan file."""
StructureLike = Union["Structure", str, "os.PathLike[str]"]
"""A ``Structure`` or the path of a structure file."""

class MaccError(Exception):
    """Base class of every error of the macc library."""

class ScenarioError(MaccError):
    """A structure cannot be used (file, array or text); the message names the block and rule."""

class PlanError(MaccError):
    """A plan cannot be used: unreadable, no plan to write, or invalid where a valid one is needed."""

class PlanningError(MaccError):
    """``high_level`` did not produce a sequence: ``"infeasible: ..."``, ``"timeout: ..."``."""

class GraphError(MaccError):
    """The action dependency graph cannot be built: an action is not executable in sequence."""

class MapfError(MaccError):
    """A MAPF instance cannot be used: malformed .map/.scen file, too few agents, bad agents."""

class ViewError(MaccError):
    """The viewer page cannot be written."""

class BatchError(MaccError):
    """A batch cannot start: a missing path, or nothing to solve."""

class Structure:
    """A goal structure and its world."""

    @staticmethod
    def load(path: PathLike, world: Optional[World] = None) -> "Structure":
        """Reads a ``.ron``, ``.npy`` (needs ``world``) or heightmap ``.txt`` file."""
    @staticmethod
    def from_numpy(
        array: Any,
        world: Optional[World] = None,
        layout: Literal["rows", "heightmap"] = "rows",
        name: str = "array",
    ) -> "Structure":
        """An ``N x 6`` integer array of rows ``[1, L, r, x, y, z]`` (``world`` required), or a
        2-D array of tower heights with ``layout="heightmap"``; checked as the same file."""
    @staticmethod
    def from_npy_bytes(data: bytes, world: World, name: str = "array") -> "Structure":
        """The bytes of a published ``.npy`` structure file."""
    @staticmethod
    def from_heightmap(
        heights: Sequence[Sequence[int]], world: Optional[World] = None, name: str = "heightmap"
    ) -> "Structure":
        """Rows of tower heights, one row per x, one column per y."""
    @staticmethod
    def from_ron(text: str, world: Optional[World] = None) -> "Structure":
        """The text of a RON scenario."""
    @property
    def name(self) -> str: ...
    @property
    def world(self) -> Tuple[int, int, int]: ...
    @property
    def blocks(self) -> List[BlockDict]: ...
    @property
    def robots(self) -> Optional[int]:
        """The default fleet a RON file gives, or None."""
    @property
    def description(self) -> Optional[str]: ...
    @property
    def path(self) -> Optional[pathlib.Path]: ...
    def to_rows(self) -> List[List[int]]:
        """Rows ``[1, L, r, x, y, z]``."""
    def to_numpy(self) -> Any:
        """An ``N x 6`` int64 numpy array of the rows."""
    def to_ron(self) -> str: ...
    def layers(self) -> str:
        """The structure drawn layer by layer (``macc show``)."""
    def __len__(self) -> int: ...

class Plan:
    """A multi-robot plan (format ``macc-plan/1``)."""

    @staticmethod
    def load(path: PathLike) -> "Plan": ...
    @staticmethod
    def from_json(text: str) -> "Plan": ...
    def to_json(self) -> str:
        """Exactly what ``macc solve --plan-out FILE.json`` writes, without the final newline."""
    def to_ron(self) -> str: ...
    def save(self, path: PathLike) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    @property
    def robots(self) -> List[List[Union[str, Dict[str, Any]]]]:
        """Per robot, its actions in the plan file's form."""
    @property
    def makespan(self) -> int: ...
    @property
    def sum_of_costs(self) -> int: ...
    @property
    def robots_used(self) -> int: ...
    def __len__(self) -> int: ...

class ActionGraph:
    """The action dependency graph: node ``i`` is ``actions[i]``; edge ``(i, j)``: ``j`` waits for ``i``."""

    @property
    def actions(self) -> List[ActionDict]: ...
    @property
    def edges(self) -> List[Tuple[int, int]]: ...
    @property
    def rounds(self) -> List[List[int]]: ...
    @property
    def critical_path(self) -> List[int]: ...
    @property
    def trip_costs(self) -> List[int]: ...
    def predecessors(self, i: int) -> List[int]: ...
    def successors(self, i: int) -> List[int]: ...
    def summary(self) -> Dict[str, int]: ...
    def to_dot(self) -> str: ...
    def to_networkx(self) -> Any:
        """A ``networkx.DiGraph``; nodes carry their action's keys, ``round`` and ``trip_cost``."""
    def __len__(self) -> int: ...

class SolveResult:
    """One structure's outcome: the ``macc solve --json`` report, the plan and its graph."""

    @property
    def scenario(self) -> str: ...
    @property
    def status(self) -> Status: ...
    @property
    def solved(self) -> bool: ...
    @property
    def stage(self) -> Optional[Literal["load", "high_level", "interface", "low_level"]]: ...
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def world(self) -> Optional[Tuple[int, int, int]]: ...
    @property
    def goal_blocks(self) -> Optional[int]: ...
    @property
    def robots_used(self) -> Optional[int]: ...
    @property
    def abstract_actions(self) -> Optional[int]: ...
    @property
    def scaffold_blocks(self) -> Optional[int]: ...
    @property
    def sum_of_costs(self) -> Optional[int]: ...
    @property
    def makespan(self) -> Optional[int]: ...
    @property
    def soc_lower_bound(self) -> Optional[int]: ...
    @property
    def valid(self) -> Optional[bool]: ...
    @property
    def rounds(self) -> Optional[int]: ...
    @property
    def largest_round(self) -> Optional[int]: ...
    @property
    def critical_path(self) -> Optional[int]: ...
    @property
    def time_s(self) -> Dict[str, Optional[float]]:
        """``high_level``, ``interface``, ``low_level``, ``validation``, ``total`` (seconds)."""
    @property
    def robots(self) -> str: ...
    @property
    def rules(self) -> str: ...
    @property
    def path(self) -> Optional[pathlib.Path]: ...
    @property
    def structure(self) -> Structure: ...
    @property
    def plan(self) -> Optional[Plan]: ...
    @property
    def abstract_sequence(self) -> List[ActionDict]:
        """The plan's ADD/REMOVE block actions in the order they happen."""
    @property
    def adg(self) -> ActionGraph:
        """The action dependency graph of ``abstract_sequence``."""
    def to_json(self) -> str:
        """The plan file's JSON (``macc solve --plan-out``); ``PlanError`` without a plan."""
    def save_plan(self, path: PathLike) -> None: ...
    def to_dict(self) -> Dict[str, Any]:
        """The ``macc solve --json`` object."""
    def report_json(self) -> str:
        """The ``macc solve --json`` line."""

class Verdict:
    """The validator's verdict; true when the plan is valid."""

    @property
    def valid(self) -> bool: ...
    @property
    def makespan(self) -> Optional[int]: ...
    @property
    def sum_of_costs(self) -> Optional[int]: ...
    @property
    def robots_used(self) -> Optional[int]: ...
    @property
    def violation(self) -> Optional[Dict[str, Any]]:
        """``step``, ``robot``, ``action``, ``other_robot``, ``rule``, ``detail``."""
    @property
    def message(self) -> Optional[str]: ...
    def to_dict(self) -> Dict[str, Any]:
        """The ``macc validate --json`` object."""
    def __bool__(self) -> bool: ...

class Batch(Iterator[SolveResult]):
    """Results of ``batch`` in the order they finish."""

    def __iter__(self) -> "Batch": ...
    def __next__(self) -> SolveResult: ...
    def close(self) -> None:
        """No further structure starts; waits for the ones being solved."""
    def __enter__(self) -> "Batch": ...
    def __exit__(self, *exc: Any) -> bool: ...
    def __len__(self) -> int: ...
    @property
    def done(self) -> int: ...

class MapfResult:
    """A MAPF run's outcome."""

    @property
    def status(self) -> Literal["solved", "infeasible", "limit_reached"]: ...
    @property
    def solved(self) -> bool: ...
    @property
    def limit(self) -> Optional[str]: ...
    @property
    def agents(self) -> int: ...
    @property
    def sum_of_costs(self) -> Optional[int]: ...
    @property
    def lower_bound(self) -> int: ...
    @property
    def makespan(self) -> Optional[int]: ...
    @property
    def high_level_generated(self) -> int: ...
    @property
    def high_level_expanded(self) -> int: ...
    @property
    def low_level_calls(self) -> int: ...
    @property
    def low_level_expansions(self) -> int: ...
    @property
    def time_ms(self) -> float: ...
    @property
    def paths(self) -> List[List[Tuple[int, int]]]:
        """``paths[a][t]``: agent ``a``'s ``(x, y)`` at time ``t``."""
    def to_dict(self) -> Dict[str, Any]:
        """The ``macc mapf --json`` object."""

def load(path: PathLike, world: Optional[World] = None) -> Structure:
    """Reads a structure file as ``macc solve`` does (``.npy`` needs ``world``)."""

def solve(
    structure: StructureLike,
    world: Optional[World] = None,
    *,
    robots: Optional[Robots] = None,
    time_limit: float = 60.0,
    rules: Rules = "cuboid",
    objective: Literal["makespan", "soc"] = "makespan",
    heuristic: Heuristic = "staircase",
    also_heuristics: Sequence[Heuristic] = (),
    high_level: Literal["astar", "tree"] = "astar",
    tree_method: str = "rmst",
    search: Literal["portfolio", "astar", "greedy"] = "portfolio",
    weight: Optional[float] = None,
    max_nodes: Optional[int] = None,
    memory_limit_mib: int = 2048,
    refine: int = 0,
    climb: int = 1000,
    thorough: bool = False,
    region: Literal["auto", "world"] = "auto",
) -> SolveResult:
    """The whole pipeline on one structure, with ``macc solve``'s options (GIL released)."""

def batch(
    paths: Union[PathLike, Sequence[PathLike]],
    world: Optional[World] = None,
    jobs: Optional[int] = None,
    progress: Union[bool, Callable[[int, int, SolveResult], Any], None] = None,
    *,
    robots: Optional[Robots] = None,
    time_limit: float = 60.0,
    rules: Rules = "cuboid",
    objective: Literal["makespan", "soc"] = "makespan",
    heuristic: Heuristic = "staircase",
    also_heuristics: Sequence[Heuristic] = (),
    high_level: Literal["astar", "tree"] = "astar",
    tree_method: str = "rmst",
    search: Literal["portfolio", "astar", "greedy"] = "portfolio",
    weight: Optional[float] = None,
    max_nodes: Optional[int] = None,
    memory_limit_mib: int = 2048,
    refine: int = 0,
    climb: int = 1000,
    thorough: bool = False,
    region: Literal["auto", "world"] = "auto",
) -> Batch:
    """Solves many structures in parallel; iterate for results as they finish."""

def high_level(
    structure: StructureLike,
    *,
    robots: Optional[Robots] = None,
    time_limit: float = 60.0,
    heuristic: Heuristic = "staircase",
    high_level: Literal["astar", "tree"] = "astar",
    tree_method: str = "rmst",
    search: Literal["portfolio", "astar", "greedy"] = "portfolio",
    weight: Optional[float] = None,
    max_nodes: Optional[int] = None,
    memory_limit_mib: int = 2048,
) -> List[ActionDict]:
    """The abstract ADD/REMOVE sequence alone; ``PlanningError`` when it fails."""

def action_graph(
    structure: StructureLike, actions: Sequence[ActionDict], robots: Optional[Robots] = None
) -> ActionGraph:
    """The interface stage on a sequence; ``GraphError`` when an action is not executable."""

def validate(
    structure: StructureLike, plan: PlanLike, rules: Rules = "cuboid", world: Optional[World] = None
) -> Verdict:
    """The independent validator's verdict (``macc validate``)."""

def view(
    structure: StructureLike, plan: PlanLike, path: PathLike, rules: Rules = "cuboid"
) -> pathlib.Path:
    """Writes the HTML 3D viewer page of a valid plan; returns the path."""

def mapf(
    map_path: PathLike,
    scen_path: PathLike,
    agents: int,
    time_limit: float = 60.0,
    objective: Literal["soc", "makespan"] = "soc",
    *,
    suboptimality: float = 1.0,
    memory_limit_mib: Optional[int] = None,
) -> MapfResult:
    """Plain MAPF with CBS on MovingAI files (``macc mapf``); ``suboptimality`` above 1 runs
    EECBS with ``sum_of_costs <= suboptimality * lower_bound``."""

def mapf_grid(
    rows: Sequence[str],
    agents: Sequence[Tuple[Tuple[int, int], Tuple[int, int]]],
    time_limit: float = 60.0,
    objective: Literal["soc", "makespan"] = "soc",
    *,
    suboptimality: float = 1.0,
    memory_limit_mib: Optional[int] = None,
) -> MapfResult:
    """Plain MAPF on a grid of text rows (``.`` free) and ``((sx, sy), (gx, gy))`` agents."""
