"""`macc.batch`: results as they finish, the same as one `macc.solve` each, progress reports,
and Ctrl-C stopping it cleanly."""

import signal
import subprocess
import sys

import macc
from conftest import REPO, SCENARIOS, figures

SMALL = SCENARIOS / "suites" / "random-8x8x4-10"


def test_batch_yields_every_structure_with_progress():
    calls = []
    b = macc.batch([SMALL], jobs=2, progress=lambda done, total, r: calls.append((done, total, r.scenario)))
    names = sorted(p.stem for p in SMALL.glob("*.ron"))
    n = len(names)
    assert len(b) == n
    results = list(b)
    assert sorted(r.scenario for r in results) == names
    assert [c[:2] for c in calls] == [(i, n) for i in range(1, n + 1)]
    assert [c[2] for c in calls] == [r.scenario for r in results]
    assert b.done == n
    # A batch result is the driver's report for that file, as `macc.solve` gives it. The high
    # level of a long search (random_8x8x4_10block_s2_n3: seconds) can expand a different
    # number of states on a loaded machine, in the command line too (docs/benchmarks.md); where
    # the expansions agree, the whole report and the plan must.
    compared = 0
    for r in results:
        assert r.solved and r.valid
        assert r.path.name == r.scenario + ".ron"
        assert macc.validate(r.path, r.plan).valid
        alone = macc.solve(r.path)
        if alone.to_dict()["high_level_expanded"] == r.to_dict()["high_level_expanded"]:
            compared += 1
            assert figures(alone.to_dict()) == figures(r.to_dict())
            assert alone.plan == r.plan
    assert compared >= n - 2


def test_batch_progress_on_stderr(capsys):
    with macc.batch([SCENARIOS / "tower_5x5x4.ron", SCENARIOS / "bridge_7x5x3.ron"], jobs=1, progress=True) as b:
        results = list(b)
    assert [r.scenario for r in results] == ["tower_5x5x4", "bridge_7x5x3"]
    err = capsys.readouterr().err
    assert "1/2 tower_5x5x4 solved" in err and "2/2 bridge_7x5x3 solved" in err


def test_unreadable_file_is_an_error_result(tmp_path):
    (tmp_path / "a_bad.ron").write_text("Scenario(")
    (tmp_path / "b_tower.ron").write_text((SCENARIOS / "tower_5x5x4.ron").read_text())
    results = {r.scenario: r for r in macc.batch(tmp_path, jobs=1)}
    assert results["a_bad"].status == "error" and results["a_bad"].stage == "load"
    assert "a_bad.ron" in results["a_bad"].reason
    assert results["b_tower"].solved


def test_ctrl_c_stops_the_batch_cleanly():
    """SIGINT after the first result: KeyboardInterrupt in the loop, no further structure
    starts, close() waits for the one being solved, the interpreter carries on."""
    script = f"""
import sys, macc
b = macc.batch([{str(SCENARIOS / "suites" / "random-10x10x5-15")!r}], jobs=1)
seen = 0
try:
    for r in b:
        seen += 1
        print("result", r.scenario, flush=True)
except KeyboardInterrupt:
    b.close()
    print("stopped", seen, len(b), b.done, flush=True)
"""
    proc = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, cwd=REPO,
    )
    first = proc.stdout.readline()
    assert first.startswith("result "), proc.stderr.read()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    last = out.strip().splitlines()[-1].split()
    assert last[0] == "stopped", out
    seen, total, done = map(int, last[1:])
    assert total == 50 and seen == done and seen < total


def test_ctrl_c_during_a_solve_is_raised_when_it_returns():
    """A solve of a 30x30 heightmap with a two-second budget, Ctrl-C after half a second: the
    planner runs to its limit (it cannot stop half-way), then KeyboardInterrupt reaches the
    caller, and Python goes on."""
    script = f"""
import os, signal, threading, macc
s = macc.load({str(SCENARIOS / "heightmaps" / "city_30x30x8.txt")!r})
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
try:
    r = macc.solve(s, time_limit=2)
    print("finished", r.status)
    sum(range(10))
except KeyboardInterrupt:
    print("interrupted")
print(macc.validate(s, {{"format": "macc-plan/1", "robots": []}}).valid)
"""
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split()[-2:] == ["interrupted", "False"], proc.stdout
