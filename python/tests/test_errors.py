"""Bad input raises the package's exceptions with the library's messages; bad arguments raise
TypeError/ValueError; nothing crashes the interpreter."""

import json

import numpy as np
import pytest

import macc
from conftest import SCENARIOS

TOWER = SCENARIOS / "tower_5x5x4.ron"


def test_exceptions_form_one_family():
    for e in (macc.ScenarioError, macc.PlanError, macc.PlanningError, macc.GraphError,
              macc.MapfError, macc.ViewError, macc.BatchError):
        assert issubclass(e, macc.MaccError) and issubclass(e, Exception)


def test_missing_and_malformed_structure_files(tmp_path):
    with pytest.raises(macc.ScenarioError, match="no_such.ron: cannot read"):
        macc.load(tmp_path / "no_such.ron")
    bad = tmp_path / "bad.ron"
    bad.write_text("Scenario(name: \"x\", world: (3, 3, 2), blocks: [(length: 1, rotation: 0, at: (1, 1, 1))])")
    with pytest.raises(macc.ScenarioError, match=r"bad.ron: block 0 \(centre \(1, 1, 1\)\): not supported"):
        macc.load(bad)
    with pytest.raises(macc.ScenarioError, match="holds no world size"):
        np.save(tmp_path / "s.npy", macc.load(TOWER).to_numpy())
        macc.load(tmp_path / "s.npy")
    with pytest.raises(macc.ScenarioError, match="unknown scenario extension"):
        macc.load(tmp_path / "s.csv")


def test_bad_arrays_are_rejected_like_files():
    rows = macc.load(TOWER).to_numpy()
    with pytest.raises(macc.ScenarioError, match="dtype"):
        macc.Structure.from_numpy(rows.astype(float), world=(5, 5, 4))
    with pytest.raises(macc.ScenarioError, match="shape"):
        macc.Structure.from_numpy(rows[:, :5], world=(5, 5, 4))
    with pytest.raises(macc.ScenarioError, match="outside the 2x2x4 world"):
        macc.Structure.from_numpy(rows, world=(2, 2, 4))
    # The bottom cube moved to the top: the cube above its old place floats.
    floating = rows.copy()
    floating[0, 5] = 3
    with pytest.raises(macc.ScenarioError, match=r"^array: block 1 \(centre \(2, 2, 1\)\): not supported"):
        macc.Structure.from_numpy(floating, world=(5, 5, 4))
    with pytest.raises(macc.ScenarioError, match="first column"):
        macc.Structure.from_numpy(np.array([[2, 1, 0, 1, 1, 0]]), world=(5, 5, 4))
    with pytest.raises(macc.ScenarioError, match="holds no world size"):
        macc.Structure.from_numpy(rows)
    with pytest.raises(macc.ScenarioError, match="negative"):
        macc.Structure.from_numpy(np.array([[1, -1]]), layout="heightmap")
    with pytest.raises(macc.ScenarioError, match="2-D"):
        macc.Structure.from_numpy(np.array([1, 2]), layout="heightmap")
    with pytest.raises(macc.ScenarioError, match="integers"):
        macc.Structure.from_numpy(np.array([[0.5]]), layout="heightmap")
    with pytest.raises(macc.ScenarioError, match="RON"):
        macc.Structure.from_ron("Scenario(")


def test_bad_arguments_are_type_and_value_errors():
    s = macc.load(TOWER)
    with pytest.raises(ValueError, match="world"):
        macc.load(TOWER, world="10x10")
    with pytest.raises(TypeError, match="world"):
        macc.load(TOWER, world=[1.5, 2, 3])
    with pytest.raises(ValueError, match="robots=0"):
        macc.solve(s, robots=0)
    with pytest.raises(ValueError, match="not a positive number of robots"):
        macc.solve(s, robots="many")
    with pytest.raises(TypeError, match="robots"):
        macc.solve(s, robots=True)
    with pytest.raises(TypeError, match='unexpected keyword argument "time_limt"'):
        macc.solve(s, time_limt=3)
    with pytest.raises(ValueError, match="time_limit"):
        macc.solve(s, time_limit=-1)
    with pytest.raises(ValueError, match="rules"):
        macc.solve(s, rules="lego")
    with pytest.raises(ValueError, match="heuristic"):
        macc.solve(s, heuristic="best")
    with pytest.raises(ValueError, match="refine and thorough"):
        macc.solve(s, rules="macc2020", refine=3)
    with pytest.raises(TypeError, match="Structure"):
        macc.solve(42)
    with pytest.raises(ValueError, match="layout"):
        macc.Structure.from_numpy(np.zeros((1, 6), dtype=int), world=(3, 3, 3), layout="cols")
    with pytest.raises(ValueError, match="jobs"):
        macc.batch(TOWER, jobs=0)
    with pytest.raises(TypeError, match="progress"):
        macc.batch(TOWER, progress="yes")


def test_structure_not_allowed_by_the_rules():
    bridge = macc.load(SCENARIOS / "bridge_7x5x3.ron")
    with pytest.raises(macc.ScenarioError, match="not allowed under rules=macc2020"):
        macc.solve(bridge, rules="macc2020")
    with pytest.raises(macc.ScenarioError, match="tree high level needs a heightmap goal"):
        macc.solve(bridge, high_level="tree")


def test_bad_plans(tmp_path):
    with pytest.raises(macc.PlanError, match="missing.json"):
        macc.Plan.load(tmp_path / "missing.json")
    with pytest.raises(macc.PlanError, match="not a valid JSON plan"):
        macc.validate(TOWER, "{ not json")
    with pytest.raises(macc.PlanError, match="expected `macc-plan/1`"):
        macc.validate(TOWER, {"format": "other", "robots": []})
    with pytest.raises(TypeError, match="Plan"):
        macc.validate(TOWER, 3.5)
    r = macc.solve(TOWER)
    plan = json.loads(r.to_json())
    plan["robots"] = plan["robots"][:1]
    verdict = macc.validate(TOWER, plan)
    assert not verdict.valid and verdict.message and verdict.violation["rule"]
    with pytest.raises(macc.PlanError, match="^invalid: step"):
        macc.view(TOWER, plan, tmp_path / "v.html")
    with pytest.raises(macc.ViewError, match="no_dir"):
        macc.view(TOWER, r.plan, tmp_path / "no_dir" / "v.html")


def test_unsolved_result_has_no_plan():
    r = macc.solve(SCENARIOS / "cantilever_9x7x4.ron", max_nodes=1, search="astar")
    assert r.status == "timeout" and r.stage == "high_level" and "node limit 1" in r.reason
    assert r.plan is None and r.makespan is None and r.valid is None
    with pytest.raises(macc.PlanError, match="no plan"):
        r.to_json()
    with pytest.raises(macc.PlanningError, match="^timeout: "):
        macc.high_level(SCENARIOS / "cantilever_9x7x4.ron", max_nodes=1, search="astar")


def test_sequences_that_cannot_be_done():
    s = macc.load(TOWER)
    remove = {"action": "remove", "length": 1, "rotation": 0, "at": (2, 2, 0)}
    with pytest.raises(macc.GraphError, match="action 0"):
        macc.action_graph(s, [remove])
    with pytest.raises(ValueError, match="action 0: length 2"):
        macc.action_graph(s, [dict(remove, length=2)])
    with pytest.raises(ValueError, match="no \"at\" key"):
        macc.action_graph(s, [{"action": "add", "length": 1, "rotation": 0}])


def test_batch_and_mapf_inputs(tmp_path):
    with pytest.raises(macc.BatchError, match="no such file or folder"):
        macc.batch([tmp_path / "nowhere"])
    with pytest.raises(macc.BatchError, match="no .ron, .npy or .txt structures"):
        macc.batch(tmp_path)
    with pytest.raises(macc.MapfError, match="cannot read"):
        macc.mapf(tmp_path / "x.map", tmp_path / "x.scen", agents=1)
    with pytest.raises(ValueError, match="agents"):
        macc.mapf(tmp_path / "x.map", tmp_path / "x.scen", agents=0)
    with pytest.raises(macc.MapfError, match="obstacle|blocked"):
        macc.mapf_grid([".@."], [((1, 0), (0, 0))])
