#!/usr/bin/env python3
"""The figures docs/RESULTS.md quotes from one campaign beyond its summary table.

Usage: campaign_figures.py DIR [BASE]

DIR is a campaign directory of `screwdriver experiment` (its trials.jsonl); BASE is the
reference method (default baseline). Prints, for every method in the campaign:
- contacts held after each step (the share of fingertips touching, over the episodes that
  ran the step) and the mean turn of each step (rad, minus the step's yaw change);
- against BASE, trial by trial: ties (|difference| < 0.05 rad, ahead / behind), ahead and
  behind by 0.05 rad or more, and the losses where both episodes dropped or only the
  method's; the mean difference over each block of 30 trials;
- compute: the median plan time at step 0, the median correction time per step, and the
  median over the episodes that ran every step of the correction's total and of the mean
  compute per step (perception + plan + correction), in ms;
- drops by the start's roll: the starts rolled by more than +0.02 rad and by less than
  -0.02 (the true roll before step 0), their count, drops and mean turn;
- the pose errors (mean |roll|, |pitch|, |yaw| in deg and the yaw's 95th percentile, as
  `report` takes it) over each method's perception steps, the share of those steps with a
  yaw error over 10 deg, and the first frames (step 0) with one.
"""
import json
import math
import sys


def load(directory):
    trials = []
    with open(f"{directory}/trials.jsonl") as f:
        for line in f:
            if line.strip():
                trials.append(json.loads(line))
    trials.sort(key=lambda t: t["trial"])
    return trials


def turned(e):
    return -e["final_yaw_change"]


def median(v):
    v = sorted(v)
    n = len(v)
    if n == 0:
        return float("nan")
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def mean(v):
    return sum(v) / len(v) if v else float("nan")


def compute_ms(s):
    ms = s["ms"]
    return ms["perception"] + ms["plan"] + ms["correction"]


def per_step(eps, f):
    steps = max(len(e["steps"]) for e in eps)
    return [mean([f(e["steps"][k]) for e in eps if len(e["steps"]) > k]) for k in range(steps)]


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    trials = load(sys.argv[1])
    base = sys.argv[2] if len(sys.argv) == 3 else "baseline"
    methods = [e["method"] for e in trials[0]["episodes"]]
    by = {m: {t["trial"]: e for t in trials for e in t["episodes"] if e["method"] == m} for m in methods}
    full_steps = max(len(e["steps"]) for m in methods for e in by[m].values())
    print(f"{sys.argv[1]}: {len(trials)} trials, methods {', '.join(methods)}\n")
    for m in methods:
        eps = list(by[m].values())
        held = per_step(eps, lambda s: sum(s["contacts_held"]) / 3)
        turn = per_step(eps, lambda s: -s["yaw_change"])
        print(f"## {m} ({len(eps)} episodes)")
        print("contacts held after each step %: " + ", ".join(f"{100 * h:.0f}" for h in held))
        print("mean turn of each step rad: " + ", ".join(f"{x:.3f}" for x in turn))
        if m != base and base in by:
            common = sorted(set(by[m]) & set(by[base]))
            d = {t: turned(by[m][t]) - turned(by[base][t]) for t in common}
            ties = [t for t in common if abs(d[t]) < 0.05]
            losses = [t for t in common if d[t] < 0]
            both_drop = sum(by[m][t]["dropped"] and by[base][t]["dropped"] for t in losses)
            only_m = sum(by[m][t]["dropped"] and not by[base][t]["dropped"] for t in losses)
            print(
                f"vs {base}: ties {len(ties)} ({sum(d[t] > 0 for t in ties)} ahead, "
                f"{sum(d[t] < 0 for t in ties)} behind); ahead by >= 0.05 in "
                f"{sum(d[t] >= 0.05 for t in common)}, behind in {sum(d[t] <= -0.05 for t in common)}; "
                f"losses {len(losses)}: both dropped {both_drop}, only {m} dropped {only_m}"
            )
            blocks = [mean([d[t] for t in common if lo <= t < lo + 30]) for lo in range(0, len(trials), 30)]
            print("30-trial blocks: " + ", ".join(f"{b:+.3f}" for b in blocks))
        step0 = [e["steps"][0]["ms"]["plan"] for e in eps if e["steps"]]
        full = [e for e in eps if len(e["steps"]) == full_steps]
        print(
            f"compute ms: plan at step 0 {median(step0):.2f}; correction per step "
            f"{median([s['ms']['correction'] for e in eps for s in e['steps']]):.2f}; over the "
            f"{len(full)} full episodes: correction total "
            f"{median([sum(s['ms']['correction'] for s in e['steps']) for e in full]):.2f}, "
            f"mean compute per step {median([mean([compute_ms(s) for s in e['steps']]) for e in full]):.2f}"
        )
        for name, rolled in (("> +0.02", lambda r: r > 0.02), ("< -0.02", lambda r: r < -0.02)):
            group = [e for e in eps if e["steps"] and rolled(e["steps"][0]["truth_rpy"][0])]
            print(
                f"starts rolled {name} rad: {len(group)}, drops {sum(e['dropped'] for e in group)} "
                f"(of {sum(e['dropped'] for e in eps)}), mean turned {mean([turned(e) for e in group]):.3f}"
            )
        if m != "expert":
            steps = [s for e in eps for s in e["steps"]]
            over = sum(abs(s["yaw_error"]) > math.radians(10) for s in steps)
            first = sum(abs(e["steps"][0]["yaw_error"]) > math.radians(10) for e in eps if e["steps"])
            print(f"yaw error over 10 deg: {over} of {len(steps)} steps ({100 * over / len(steps):.1f}%), {first} first frames")
            yaw = sorted(abs(s["yaw_error"]) for s in steps)
            print(
                f"pose over {len(steps)} steps: roll "
                f"{math.degrees(mean([abs(s['estimate_rpy'][0] - s['truth_rpy'][0]) for s in steps])):.3f}, pitch "
                f"{math.degrees(mean([abs(s['estimate_rpy'][1] - s['truth_rpy'][1]) for s in steps])):.3f}, yaw "
                f"{math.degrees(mean(yaw)):.2f}, p95 {math.degrees(yaw[int(0.95 * len(yaw))]):.2f} deg"
            )
        print()


if __name__ == "__main__":
    main()
