#!/usr/bin/env python3
"""Compare a `macc batch --out` JSON-lines file with the published planner's measurements.

Usage: compare_anchors.py OURS.jsonl ANCHORS.csv

Prints markdown: solved counts on the structures the anchors cover, and for the structures both
solved, how often our abstract actions, makespan and sum of costs are lower / equal / higher,
with the medians of both. Only the standard library is used.
"""

import csv
import json
import statistics
import sys


def main(ours_path, anchors_path):
    ours = {}
    with open(ours_path) as f:
        for line in f:
            line = line.strip()
            if line:
                r = json.loads(line)
                ours[r["scenario"]] = r
    with open(anchors_path) as f:
        anchors = {row["structure"]: row for row in csv.DictReader(f)}

    covered = [name for name in anchors if name in ours]
    if not covered:
        sys.exit("no structure of the anchors is in the JSON lines")
    ours_solved = [n for n in covered if ours[n]["status"] == "solved"]
    theirs_solved = [n for n in covered if anchors[n]["status"] == "SUCCESS"]
    both = [n for n in covered if n in ours_solved and n in theirs_solved]
    print(f"structures covered by both: {len(covered)}")
    print(f"solved: ours {len(ours_solved)}, published planner {len(theirs_solved)}, both {len(both)}")
    only_ours = sorted(set(ours_solved) - set(theirs_solved))
    only_theirs = sorted(set(theirs_solved) - set(ours_solved))
    print(f"solved only by ours: {len(only_ours)}; only by the published planner: {len(only_theirs)}"
          + (f" ({', '.join(only_theirs)})" if only_theirs else ""))
    print()
    print("| on the structures both solve | ours lower | equal | ours higher | median ours | median published |")
    print("|---|---|---|---|---|---|")
    for label, key_ours, key_theirs in [
        ("abstract actions", "abstract_actions", "abstract_actions"),
        ("makespan", "makespan", "makespan"),
        ("sum of costs", "sum_of_costs", "sum_of_costs"),
        ("robots used", "robots_used", "robots_used"),
    ]:
        a = [float(ours[n][key_ours]) for n in both]
        b = [float(anchors[n][key_theirs]) for n in both]
        lower = sum(x < y for x, y in zip(a, b))
        equal = sum(x == y for x, y in zip(a, b))
        higher = sum(x > y for x, y in zip(a, b))
        print(f"| {label} | {lower} | {equal} | {higher} | {statistics.median(a):g} | {statistics.median(b):g} |")
    print()
    print("| seconds, on the structures both solve | median ours | median published |")
    print("|---|---|---|")
    for label, key_ours, key_theirs in [
        ("high level", "high_level", "t_high_level_s"),
        ("interface", "interface", "t_interface_s"),
        ("low level", "low_level", "t_low_level_s"),
        ("total", "total", "t_total_s"),
    ]:
        a = [float(ours[n]["time_s"][key_ours]) for n in both]
        b = [float(anchors[n][key_theirs]) for n in both]
        print(f"| {label} | {statistics.median(a):.3g} | {statistics.median(b):.3g} |")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
