#!/usr/bin/env python3
"""Summarise a sensitivity sweep folder (pursuit sweep --out DIR) as a Markdown table.

Per condition, over its seeds: mean and [min, max] of
  first  - capture rate over the first 100 training rounds (rounds.csv)
  all    - capture rate over all training rounds (summary.json capture_rate)
  last   - capture rate over the last K training rounds (rounds.csv, K = --last, default 500)
  eval@R - greedy evaluation capture rate at each checkpoint R (summary.json checkpoints)
  cyc    - mean cycles of a captured training round in the last K rounds
Usage: python3 summarise.py DIR [--last K]
"""
import csv, json, os, statistics, sys

def main():
    args = sys.argv[1:]
    last = 500
    if "--last" in args:
        i = args.index("--last"); last = int(args[i + 1]); del args[i:i + 2]
    root = args[0]
    order = []
    cmds = os.path.join(root, "commands.txt")
    conds = sorted(d for d in os.listdir(root)
                   if os.path.isdir(os.path.join(root, d)) and d != "logs")
    if os.path.exists(cmds):  # keep the sweep file's condition order
        for line in open(cmds):
            for c in conds:
                if f"/{c}/seed-" in line and c not in order:
                    order.append(c)
    order += [c for c in conds if c not in order]
    rows = []
    cps_all = set()
    for c in order:
        per = []
        for s in sorted(os.listdir(os.path.join(root, c))):
            d = os.path.join(root, c, s)
            sj = os.path.join(d, "summary.json")
            if not os.path.exists(sj):
                continue
            j = json.load(open(sj))
            if j.get("stopped", False):
                # Stopped part-way (Ctrl-C, scancel, a lost robot): not the run asked for.
                print(f"summarise: {d}: stopped before its end, left out", file=sys.stderr)
                continue
            tr = [r for r in csv.DictReader(open(os.path.join(d, "rounds.csv"))) if r["phase"] == "train"]
            tail = tr[-last:]
            caps = [int(r["cycles"]) for r in tail if r["captured"] == "1"]
            ev = {cp["rounds"]: cp["eval"]["rate"] for cp in j.get("checkpoints", [])
                  if cp.get("eval") and cp["eval"].get("rounds", 0) > 0}
            cps_all.update(ev)
            first = tr[:100]
            per.append(dict(seed=s, all=j["capture_rate"], last=len(caps) / max(1, len(tail)),
                            first=sum(r["captured"] == "1" for r in first) / max(1, len(first)),
                            cyc=statistics.mean(caps) if caps else float("nan"), ev=ev))
        rows.append((c, per))
    cps = sorted(cps_all)
    def fmt(vals, pct=True):
        vals = [v for v in vals if v == v]
        if not vals:
            return "-"
        m = statistics.mean(vals)
        if pct:
            return f"{100*m:.1f} [{100*min(vals):.1f}, {100*max(vals):.1f}]"
        return f"{m:.0f}"
    head = ["condition", "seeds", "train, first 100", "train, all rounds", f"train, last {last}"] + \
           [f"eval @{r}" for r in cps] + ["cycles/capture"]
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join(["---"] + ["---:"] * (len(head) - 1)) + "|")
    for c, per in rows:
        cells = [c, str(len(per)), fmt([p["first"] for p in per]), fmt([p["all"] for p in per]),
                 fmt([p["last"] for p in per])]
        cells += [fmt([p["ev"].get(r, float("nan")) for p in per]) for r in cps]
        cells.append(fmt([p["cyc"] for p in per], pct=False))
        print("| " + " | ".join(cells) + " |")

if __name__ == "__main__":
    main()
