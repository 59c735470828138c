"""Compares `macc.batch` with the command line's `macc batch --out FILE.jsonl` on one suite,
structure by structure, and measures the Python overhead per structure.

    target/release/macc batch SUITE --world 10x10x5 --jobs 2 --out cli.jsonl
    python python/tools/compare_batch.py SUITE --world 10x10x5 --jobs 2 --cli cli.jsonl

It prints how many structures have the same figures (every report key but the times), lists
the others, and then solves every structure once more with `macc.solve` one after the other:
the overhead of a structure is the wall time of the call minus the report's own total (the
driver's stages), that is the time spent converting arguments, releasing and taking the GIL
and building the result.
"""

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import macc

TIME_KEYS = {"time_s", "climb", "refinement", "candidates"}


def figures(report):
    return {k: v for k, v in report.items() if k not in TIME_KEYS}


def compare(ours, theirs):
    same, different = 0, []
    for name in sorted(theirs):
        if name not in ours:
            different.append((name, "missing from macc.batch"))
        elif figures(ours[name]) == figures(theirs[name]):
            same += 1
        else:
            a, b = figures(ours[name]), figures(theirs[name])
            keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            different.append((name, ", ".join(f"{k}: {a.get(k)} vs {b.get(k)}" for k in keys)))
    different += [(n, "missing from the CLI file") for n in sorted(set(ours) - set(theirs))]
    return same, different


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("suite")
    ap.add_argument("--world")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cli", required=True, help="the --out file of `macc batch` (same options)")
    args = ap.parse_args()
    theirs = {}
    for line in Path(args.cli).read_text().splitlines():
        if line.strip():
            r = json.loads(line)
            theirs[r["scenario"]] = r

    t0 = time.perf_counter()
    ours = {r.scenario: r.to_dict() for r in macc.batch(args.suite, world=args.world, jobs=args.jobs, progress=True)}
    wall = time.perf_counter() - t0
    same, different = compare(ours, theirs)
    print(f"macc.batch --jobs {args.jobs}: {len(ours)} structures in {wall:.1f} s; "
          f"{same} with the same figures as {args.cli}, {len(different)} different")
    for name, what in different:
        print(f"  {name}: {what}")

    paths = sorted(p for p in Path(args.suite).iterdir() if p.suffix in (".npy", ".ron", ".txt"))
    structures = [macc.load(p, world=args.world) for p in paths]
    overheads, sequential = [], {}
    for s in structures:
        t = time.perf_counter()
        r = macc.solve(s)
        overheads.append(time.perf_counter() - t - r.time_s["total"])
        sequential[r.scenario] = r.to_dict()
    same_seq, different_seq = compare(sequential, theirs)
    ms = [o * 1e3 for o in overheads]
    print(f"macc.solve one by one: {same_seq} with the same figures, {len(different_seq)} different")
    for name, what in different_seq:
        print(f"  {name}: {what}")
    print(f"Python overhead per structure (wall - time_s.total): median {statistics.median(ms):.3f} ms, "
          f"mean {statistics.mean(ms):.3f} ms, max {max(ms):.3f} ms over {len(ms)}")
    return 0 if not different else 1


if __name__ == "__main__":
    sys.exit(main())
