#!/usr/bin/env python3
"""Two `macc batch --out` files of the same suite, structure by structure.

Usage: side_by_side.py OLD.jsonl NEW.jsonl LABEL

Prints one Markdown row: solved and valid (old / new), structures better / worse in
(makespan, sum of costs) lexicographically, median sum of costs over its lower bound, the
(sub-)rounds of the returned plans solved by CBS (of them by the bounded tier), by prioritized
planning and sequentially, and the median total and low-level seconds; then, on stderr, which
first plans the new file's returned plans were made from and every structure that is worse.
"""
import json
import statistics
import sys


def load(path):
    with open(path) as f:
        lines = (json.loads(line) for line in f if line.strip())
        return {d["scenario"]: d for d in lines if "scenario" in d}


def figures(reports):
    solved = sum(1 for d in reports if d["status"] == "solved" and d.get("valid"))
    ratio = statistics.median(
        d["sum_of_costs"] / d["soc_lower_bound"]
        for d in reports
        if d.get("sum_of_costs") and d.get("soc_lower_bound")
    )
    count = lambda field: sum(d.get(field) or 0 for d in reports)
    bounded = sum((d.get("low_level_rounds") or {}).get("bounded_cbs", 0) for d in reports)
    seconds = lambda stage: statistics.median(
        d["time_s"][stage] for d in reports if d["time_s"].get(stage) is not None
    )
    return {
        "solved": solved,
        "ratio": ratio,
        "cbs": count("rounds_cbs"),
        "bounded": bounded,
        "prioritized": count("rounds_prioritized"),
        "sequential": count("rounds_sequential"),
        "total": seconds("total"),
        "low_level": seconds("low_level"),
    }


def main():
    old, new, label = load(sys.argv[1]), load(sys.argv[2]), sys.argv[3]
    names = sorted(set(old) & set(new))
    a = figures([old[n] for n in names])
    b = figures([new[n] for n in names])
    better, worse = [], []
    for n in names:
        if old[n].get("makespan") is None or new[n].get("makespan") is None:
            continue
        ka = (old[n]["makespan"], old[n]["sum_of_costs"])
        kb = (new[n]["makespan"], new[n]["sum_of_costs"])
        if kb < ka:
            better.append(n)
        elif kb > ka:
            worse.append((n, ka, kb))
    print(
        f"| {label} | {a['solved']} / {b['solved']} | {len(better)} / {len(worse)} "
        f"| {a['ratio']:.3f} / {b['ratio']:.3f} "
        f"| {a['cbs']} / {b['cbs']} ({b['bounded']} bounded) "
        f"| {a['prioritized']} / {b['prioritized']} | {a['sequential']} / {b['sequential']} "
        f"| {a['total']:.3f} / {b['total']:.3f} | {a['low_level']:.3f} / {b['low_level']:.3f} |"
    )
    kept = {}
    for n in names:
        plan = (new[n].get("low_level_rounds") or {}).get("kept_plan")
        if plan:
            kept[plan] = kept.get(plan, 0) + 1
    print("returned plans made from:", dict(sorted(kept.items())), file=sys.stderr)
    for n, ka, kb in worse:
        print(f"worse: {n} {ka} -> {kb}", file=sys.stderr)


if __name__ == "__main__":
    main()
