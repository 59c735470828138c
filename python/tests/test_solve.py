"""`macc.load`, `macc.solve` and the result: the repository's own structures solved, every plan
validated, the JSON plan round-tripped through the CLI's `macc validate`, the same report as
`macc solve --json`, and the abstract sequence and graph."""

import json

import pytest

import macc
from conftest import REPO, SCENARIOS, figures

OWN = [
    SCENARIOS / "tower_5x5x4.ron",
    SCENARIOS / "bridge_7x5x3.ron",
    SCENARIOS / "cantilever_9x7x4.ron",
    *sorted((SCENARIOS / "suites" / "random-8x8x4-10").glob("*.ron")),
]

# RULES.md §7: the keys every report has.
SECTION_7 = [
    "scenario", "status", "stage", "reason", "world", "goal_blocks", "robots_used",
    "abstract_actions", "scaffold_blocks", "sum_of_costs", "makespan", "soc_lower_bound",
    "valid", "time_s", "rounds", "largest_round", "critical_path",
]


def test_load_reads_a_ron_structure():
    s = macc.load(SCENARIOS / "tower_5x5x4.ron")
    assert s.name == "tower_5x5x4"
    assert s.world == (5, 5, 4)
    assert len(s) == 3
    assert s.blocks[2] == {"length": 1, "rotation": 0, "at": (2, 2, 2)}
    assert "z = 2" in s.layers()
    assert macc.Structure.from_ron(s.to_ron()) == s


@pytest.mark.parametrize("path", OWN, ids=lambda p: p.stem)
def test_every_own_structure_is_solved_and_its_plan_valid(path):
    s = macc.load(path)
    r = macc.solve(s)
    assert r.status == "solved", r.reason
    assert r.solved and r.valid is True
    report = r.to_dict()
    assert list(report)[: len(SECTION_7)] == SECTION_7
    assert report["scenario"] == path.stem
    assert r.world == s.world and r.goal_blocks == len(s)
    assert set(r.time_s) == {"high_level", "interface", "low_level", "validation", "total"}
    verdict = macc.validate(s, r.plan)
    assert verdict and verdict.valid
    assert (verdict.makespan, verdict.sum_of_costs, verdict.robots_used) == (
        r.makespan, r.sum_of_costs, r.robots_used
    )
    assert r.sum_of_costs >= r.soc_lower_bound
    # The plan object agrees with the validator's figures.
    assert (r.plan.makespan, r.plan.sum_of_costs, r.plan.robots_used) == (
        r.makespan, r.sum_of_costs, r.robots_used
    )


def test_plan_json_round_trips_through_the_cli(tmp_path, run_cli):
    path = SCENARIOS / "bridge_7x5x3.ron"
    r = macc.solve(path)
    assert r.solved
    plan_file = tmp_path / "bridge.json"
    r.save_plan(plan_file)
    assert plan_file.read_text() == r.to_json() + "\n"
    assert macc.Plan.from_json(r.to_json()) == r.plan
    assert macc.Plan.load(plan_file) == r.plan
    verdict = json.loads(run_cli("validate", path, plan_file, "--json").stdout)
    assert verdict == macc.validate(path, plan_file).to_dict()
    assert verdict["valid"] is True
    assert verdict["makespan"] == r.makespan and verdict["sum_of_costs"] == r.sum_of_costs
    # A plan the CLI rejects is rejected with the same first violation.
    broken = json.loads(r.to_json())
    broken["robots"][0]["actions"] = broken["robots"][0]["actions"][:-1]
    (tmp_path / "broken.json").write_text(json.dumps(broken))
    cli = run_cli("validate", path, tmp_path / "broken.json", "--json", check_codes=(1,))
    ours = macc.validate(path, broken)
    assert not ours and ours.violation is not None
    assert json.loads(cli.stdout) == ours.to_dict()


@pytest.mark.parametrize("name", ["tower_5x5x4", "cantilever_9x7x4"])
def test_same_report_and_plan_file_as_macc_solve(tmp_path, run_cli, name):
    path = SCENARIOS / f"{name}.ron"
    cli_plan = tmp_path / "cli.json"
    cli = json.loads(run_cli("solve", path, "--json", "--plan-out", cli_plan).stdout)
    r = macc.solve(path)
    assert figures(r.to_dict()) == figures(cli)
    assert json.loads(r.report_json())["scenario"] == cli["scenario"]
    assert r.to_json() + "\n" == cli_plan.read_text()


def test_options_reach_the_planner():
    path = SCENARIOS / "tower_5x5x4.ron"
    one = macc.solve(path, robots=1)
    assert one.solved and one.robots == "1" and one.robots_used == 1
    two = macc.solve(path, robots=2, time_limit=30, heuristic="paper", climb=0)
    assert two.solved and two.robots == "2" and two.robots_used <= 2
    cube = macc.solve(path, rules="macc2020")
    assert cube.solved and cube.rules == "macc2020"
    assert macc.validate(path, cube.plan, rules="macc2020").valid
    assert json.loads(cube.report_json())["objective"] == "makespan"
    by_soc = macc.solve(path, rules="macc2020", objective="soc")
    assert by_soc.solved and json.loads(by_soc.report_json())["objective"] == "soc"
    assert macc.validate(path, by_soc.plan, rules="macc2020").valid
    with pytest.raises(ValueError, match="macc2020"):
        macc.solve(path, objective="soc")
    with pytest.raises(ValueError, match="objective"):
        macc.solve(path, rules="macc2020", objective="fast")


def test_abstract_sequence_and_graph():
    s = macc.load(SCENARIOS / "bridge_7x5x3.ron")
    r = macc.solve(s)
    seq = r.abstract_sequence
    assert len(seq) == r.abstract_actions
    adds = [a for a in seq if a["action"] == "add"]
    removes = [a for a in seq if a["action"] == "remove"]
    assert len(adds) == len(s) + r.scaffold_blocks and len(removes) == r.scaffold_blocks
    g = r.adg
    assert len(g) == len(seq) and g.actions == seq
    assert all(i < j for i, j in g.edges)
    assert sorted(i for rnd in g.rounds for i in rnd) == list(range(len(seq)))
    for i, j in g.edges:
        assert j in g.successors(i) and i in g.predecessors(j)
    nx = pytest.importorskip("networkx")
    dg = g.to_networkx()
    assert nx.is_directed_acyclic_graph(dg)
    assert dg.number_of_nodes() == len(seq) and dg.number_of_edges() == len(g.edges)
    assert dg.nodes[0]["action"] == seq[0]["action"] and "round" in dg.nodes[0]
    assert g.to_dot().startswith("digraph adg")


def test_stages_one_by_one_agree_with_solve():
    s = macc.load(SCENARIOS / "cantilever_9x7x4.ron")
    seq = macc.high_level(s)
    r = macc.solve(s, climb=0)
    assert len(seq) == r.abstract_actions
    g = macc.action_graph(s, seq)
    assert g.summary()["rounds"] == r.rounds
    assert g.summary()["critical_path"] == r.critical_path
    # One robot keeps the order; only cubes may be turned (shorter trips).
    one = macc.action_graph(s, seq, robots=1)
    assert [(a["action"], a["length"], a["at"]) for a in one.actions] == [
        (a["action"], a["length"], a["at"]) for a in seq
    ]


def test_view_writes_the_html_page(tmp_path):
    path = SCENARIOS / "tower_5x5x4.ron"
    r = macc.solve(path)
    out = macc.view(path, r.plan, tmp_path / "tower.html")
    text = (tmp_path / "tower.html").read_text()
    assert str(out).endswith("tower.html")
    assert text.lstrip().lower().startswith("<!doctype html") and "three" in text.lower()
    assert len(text) > 100_000  # three.js is inlined


def test_readme_example_runs_as_shown(tmp_path):
    """The README's Python example, run as it is written, from a folder holding `scenarios`."""
    text = (REPO / "README.md").read_text()
    section = text.split("## Python", 1)[1]
    code = section.split("```python", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) <= 10
    (tmp_path / "scenarios").symlink_to(SCENARIOS)
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert "solved" in proc.stdout
    assert (tmp_path / "tower.html").stat().st_size > 100_000


def test_a_small_structure_in_a_large_world_is_planned_in_a_region():
    path = REPO / "scenarios" / "suites" / "bigworld-15" / "random_10x10x5_15block_s1_n0_in_50x50x10.ron"
    r = macc.solve(path, region="auto")
    assert r.solved and macc.validate(path, r.plan).valid
    region = json.loads(r.report_json())["region"]
    assert region is not None and region["dims"][0] < 50 and region["fallback"] is None
    small = macc.solve(REPO / "scenarios" / "tower_5x5x4.ron", region="auto")
    assert small.solved and json.loads(small.report_json()).get("region") is None
    with pytest.raises(ValueError, match="region"):
        macc.solve(path, region="nowhere")
