#!/usr/bin/env python3
"""Two campaigns of the same trials, method by method: the paired difference B - A.

Usage: paired_campaigns.py DIR_A DIR_B [METHOD,...]

Reads DIR/trials.jsonl of each (a campaign directory of `screwdriver experiment`) and prints
a Markdown table: turned in A and in B (rad, minus the final yaw change), the mean of the
per-trial differences B - A with its 95% paired bootstrap interval (the trials resampled
4,000 times, seeded, so a re-run prints the same), the share of trials where B turned
farther, the drop rates, the contacts held, the jerk (mean |third difference| of the hand
joints) and the median correction time per step (ms) in A and B, as `report` computes them. Only trials present in both are
paired; the count is printed.
"""
import json
import random
import sys

from campaign_figures import mean, median, turned


def episodes(directory):
    """{method: {trial: episode}} of a campaign directory."""
    out = {}
    with open(f"{directory}/trials.jsonl") as f:
        for line in f:
            if not line.strip():
                continue
            t = json.loads(line)
            for e in t["episodes"]:
                out.setdefault(e["method"], {})[t["trial"]] = e
    return out


def jerk(e):
    q = [s["hand_q"] for s in e["steps"]]
    total, count = 0.0, 0
    for i in range(len(q) - 3):
        for a, b, c, d in zip(q[i], q[i + 1], q[i + 2], q[i + 3]):
            total += abs(d - 3 * c + 3 * b - a)
            count += 1
    return total / count if count else 0.0


def contact_share(e):
    n = 3 * len(e["steps"])
    return sum(sum(s["contacts_held"]) for s in e["steps"]) / n if n else 0.0


def correction_ms(es):
    return median([s["ms"]["correction"] for e in es for s in e["steps"]])


def paired_ci95(diffs, seed=11, resamples=4000):
    rng = random.Random(seed)
    n = len(diffs)
    means = sorted(mean([diffs[rng.randrange(n)] for _ in range(n)]) for _ in range(resamples))
    return means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    a, b = episodes(sys.argv[1]), episodes(sys.argv[2])
    methods = sys.argv[3].split(",") if len(sys.argv) == 4 else [m for m in a if m in b]
    print(f"A = {sys.argv[1]}, B = {sys.argv[2]}\n")
    print("| method | trials | turned: A / B | B - A (paired 95% CI) | B wins | drops: A / B | contacts held: A / B | jerk: A / B | correction ms/step: A / B |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for m in methods:
        if m not in a or m not in b:
            sys.exit(f"method {m} is not in both campaigns")
        trials = sorted(set(a[m]) & set(b[m]))
        ea, eb = [a[m][t] for t in trials], [b[m][t] for t in trials]
        diffs = [turned(y) - turned(x) for x, y in zip(ea, eb)]
        lo, hi = paired_ci95(diffs)
        wins = sum(d > 0 for d in diffs) / len(diffs)
        drops = lambda es: 100 * sum(e["dropped"] for e in es) / len(es)
        print(
            f"| {m} | {len(trials)} | {mean([turned(e) for e in ea]):.3f} / {mean([turned(e) for e in eb]):.3f} "
            f"| {mean(diffs):+.3f} ({lo:+.3f}, {hi:+.3f}) | {100 * wins:.1f}% "
            f"| {drops(ea):.1f}% / {drops(eb):.1f}% "
            f"| {100 * mean([contact_share(e) for e in ea]):.1f}% / {100 * mean([contact_share(e) for e in eb]):.1f}% "
            f"| {mean([jerk(e) for e in ea]):.4f} / {mean([jerk(e) for e in eb]):.4f} "
            f"| {correction_ms(ea):.2f} / {correction_ms(eb):.2f} |"
        )


if __name__ == "__main__":
    main()
