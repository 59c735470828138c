"""`macc.mapf` and `macc.mapf_grid` on a hand-checked case.

On an open 3x3 grid, agent A goes from (0, 1) to (2, 1) and agent B the other way. A path
from one side to the other has 2 moves through the centre (1, 1) or 4 around it. If A goes
through the centre (there at time 1, at B's start at time 2), B must leave its start by time 2
without entering the centre at time 1 (A is there) or at time 2 (a swap with A), so B steps
aside and needs 4 moves: the optimum is 2 + 4, sum of costs 6 and makespan 4. In a 1x3
corridor the same swap is impossible."""

import macc

GRID = ["...", "...", "..."]
SWAP = [((0, 1), (2, 1)), ((2, 1), (0, 1))]


def check_paths(result, agents):
    paths = result.paths
    assert [p[0] for p in paths] == [a[0] for a in agents]
    assert [p[-1] for p in paths] == [a[1] for a in agents]
    horizon = max(len(p) for p in paths)
    at = lambda p, t: p[min(t, len(p) - 1)]
    for t in range(horizon):
        cells = [at(p, t) for p in paths]
        assert len(set(cells)) == len(cells), f"vertex conflict at {t}"
        for p in paths:
            a, b = at(p, t), at(p, t + 1)
            assert abs(a[0] - b[0]) + abs(a[1] - b[1]) <= 1
        if t + 1 < horizon:
            moves = {(at(p, t), at(p, t + 1)) for p in paths}
            assert not any((b, a) in moves for a, b in moves if a != b), f"swap at {t}"
    assert sum(len(p) - 1 for p in paths) == result.sum_of_costs


def test_swap_on_an_open_grid():
    r = macc.mapf_grid(GRID, SWAP)
    assert r.status == "solved" and r.solved
    assert (r.sum_of_costs, r.makespan) == (6, 4)
    check_paths(r, SWAP)
    assert sorted(len(p) - 1 for p in r.paths) == [2, 4]
    assert r.to_dict()["sum_of_costs"] == 6


def test_swap_in_a_corridor_is_infeasible():
    r = macc.mapf_grid(["..."], [((0, 0), (2, 0)), ((2, 0), (0, 0))])
    assert r.status == "infeasible" and not r.solved and r.paths == []


def test_movingai_files_give_the_same_answer(tmp_path):
    (tmp_path / "open.map").write_text("type octile\nheight 3\nwidth 3\nmap\n" + "\n".join(GRID) + "\n")
    lines = ["version 1"] + [
        f"0\topen.map\t3\t3\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t2" for s, g in SWAP
    ]
    (tmp_path / "open.scen").write_text("\n".join(lines) + "\n")
    r = macc.mapf(tmp_path / "open.map", tmp_path / "open.scen", agents=2)
    assert (r.status, r.sum_of_costs, r.makespan) == ("solved", 6, 4)
    check_paths(r, SWAP)
    by_makespan = macc.mapf(tmp_path / "open.map", tmp_path / "open.scen", agents=2, objective="makespan")
    assert (by_makespan.makespan, by_makespan.sum_of_costs) == (4, 6)
    assert macc.mapf(tmp_path / "open.map", tmp_path / "open.scen", agents=1).sum_of_costs == 2


# Eight agents crossing a 5x5 grid with a wall in the middle row but for two gaps: enough
# conflicts for the bounded search to have a choice.
CROWD_GRID = [".....", ".....", "#.#.#", ".....", "....."]
CROWD = [((x, 0), (4 - x, 4)) for x in range(4)] + [((x, 4), (4 - x, 0)) for x in range(1, 5)]


def test_bounded_search_stays_within_its_factor_of_the_lower_bound():
    optimal = macc.mapf_grid(CROWD_GRID, CROWD)
    assert optimal.solved and optimal.lower_bound == optimal.sum_of_costs
    check_paths(optimal, CROWD)
    for w in (1.1, 1.5, 3.0):
        bounded = macc.mapf_grid(CROWD_GRID, CROWD, suboptimality=w)
        assert bounded.solved
        check_paths(bounded, CROWD)
        assert bounded.lower_bound <= optimal.sum_of_costs <= bounded.sum_of_costs
        assert bounded.sum_of_costs <= w * bounded.lower_bound


def test_bad_bounded_keywords_are_value_errors():
    import pytest

    with pytest.raises(ValueError, match="suboptimality"):
        macc.mapf_grid(GRID, SWAP, suboptimality=0.5)
    with pytest.raises(ValueError, match="sum of costs only"):
        macc.mapf_grid(GRID, SWAP, suboptimality=1.2, objective="makespan")
    with pytest.raises(ValueError, match="memory_limit_mib"):
        macc.mapf_grid(GRID, SWAP, memory_limit_mib=0)
    with pytest.raises(TypeError, match="suboptimalty"):
        macc.mapf_grid(GRID, SWAP, suboptimalty=1.2)
