"""numpy input equals file input: the published `.npy` rows and heightmap arrays give the same
structures, and the same plans, as the files."""

import numpy as np
import pytest

import macc
from conftest import SCENARIOS, figures


def rows_of(path):
    return macc.load(path).to_numpy()


def test_npy_rows_equal_the_npy_file(tmp_path):
    s = macc.load(SCENARIOS / "cantilever_9x7x4.ron")
    rows = s.to_numpy()
    assert rows.dtype == np.int64 and rows.shape == (len(s), 6)
    assert (rows[:, 0] == 1).all()
    np.save(tmp_path / "cantilever_9x7x4.npy", rows)
    from_file = macc.load(tmp_path / "cantilever_9x7x4.npy", world=(9, 7, 4))
    from_array = macc.Structure.from_numpy(rows, world=(9, 7, 4))
    assert from_file == from_array == s
    assert from_array.blocks == from_file.blocks
    assert macc.Structure.from_npy_bytes((tmp_path / "cantilever_9x7x4.npy").read_bytes(), "9x7x4") == s
    # Other integer dtypes and plain lists are the same structure.
    assert macc.Structure.from_numpy(rows.astype(np.int32), world="9x7x4") == s
    assert macc.Structure.from_numpy(rows.tolist(), world=(9, 7, 4)) == s


def test_array_and_file_give_the_same_plan(tmp_path):
    path = SCENARIOS / "suites" / "random-8x8x4-10" / "random_8x8x4_10block_s2_n1.ron"
    s = macc.load(path)
    np.save(tmp_path / "s.npy", s.to_numpy())
    a = macc.solve(macc.Structure.from_numpy(s.to_numpy(), world=s.world))
    b = macc.solve(tmp_path / "s.npy", world=s.world)
    c = macc.solve(s)
    assert a.solved and b.solved and c.solved
    assert figures(a.to_dict()) == figures(b.to_dict()) == figures(c.to_dict())
    assert a.plan == b.plan == c.plan


@pytest.mark.parametrize("name", ["blocks_30x30x8", "city_30x30x8"])
def test_heightmap_array_equals_the_heightmap_file(name):
    path = SCENARIOS / "heightmaps" / f"{name}.txt"
    heights = np.loadtxt(path, dtype=np.int64, ndmin=2)
    from_file = macc.load(path)
    from_array = macc.Structure.from_numpy(heights, layout="heightmap")
    assert from_file == from_array
    assert from_array.world == from_file.world
    assert macc.Structure.from_heightmap(heights.tolist()) == from_file
    assert sum(int(h) for h in heights.flat) == len(from_file)


def test_small_heightmap_array_is_solved():
    heights = np.array([[0, 0, 0, 0], [0, 1, 2, 0], [0, 1, 1, 0], [0, 0, 0, 0]])
    s = macc.Structure.from_numpy(heights, layout="heightmap", name="steps")
    assert s.world == (4, 4, 3) and len(s) == 5
    r = macc.solve(s)
    assert r.solved and r.scenario == "steps"
    assert macc.validate(s, r.plan).valid
