#!/usr/bin/env python3
"""Summarise fidelity sweeps (conditions named READING.CONDITION) as the study's tables.

For each sweep folder and reading: the mean over seeds of the greedy evaluation capture rate at
each checkpoint for the conditions advanced, simple and noform (advanced without formation), the
training capture rate over the last K training rounds, and the two differences the paper's shape
is about: advanced - simple (Table 2) and advanced - noform (Section V.B). With --csv FILE every
number is also written one row per (sweep, reading, condition, checkpoint), for plotting.

Usage: python3 summarise.py DIR [DIR ...] [--last K] [--csv FILE] [--ci] [--dat FILE]
  --ci   print each evaluation cell as mean [95% t-interval across seeds] (the report tables)
  --compact  one short row per reading: eval at the first and last checkpoint of each condition
         and the two differences at the last (the screening table of docs/results-fidelity.md)
  --dat  write, per sweep and reading, the mean eval rate at the last checkpoint of advanced,
         simple and noform as a gnuplot data file (one block per sweep; plot_screen.gp draws it)
"""
import csv
import json
import math
import os
import statistics
import sys

T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
       10: 2.228, 11: 2.201, 12: 2.179, 14: 2.145, 19: 2.093, 29: 2.045}


def t95(df):
    if df in T95:
        return T95[df]
    keys = sorted(k for k in T95 if k <= df)
    return T95[keys[-1]] if keys else 12.706


def mean_ci(vals):
    vals = [v for v in vals if v == v]
    if not vals:
        return float("nan"), float("nan"), float("nan")
    m = statistics.mean(vals)
    if len(vals) < 2:
        return m, float("nan"), float("nan")
    h = t95(len(vals) - 1) * statistics.stdev(vals) / math.sqrt(len(vals))
    return m, m - h, m + h


def load_run(d, last):
    sj = os.path.join(d, "summary.json")
    if not os.path.exists(sj):
        return None
    j = json.load(open(sj))
    if j.get("stopped", False):
        # Stopped part-way (Ctrl-C, scancel, a lost robot): not the run asked for.
        print(f"summarise: {d}: stopped before its end, left out", file=sys.stderr)
        return None
    ev = {cp["rounds"]: cp["eval"]["rate"] for cp in j.get("checkpoints", [])
          if cp.get("eval") and cp["eval"].get("rounds", 0) > 0}
    with open(os.path.join(d, "rounds.csv")) as f:
        tr = [r for r in csv.DictReader(f) if r["phase"] == "train"]
    tail = tr[-last:]
    caps = [int(r["cycles"]) for r in tail if r["captured"] == "1"]
    return dict(ev=ev, last=len(caps) / max(1, len(tail)),
                cyc=statistics.mean(caps) if caps else float("nan"), rounds=len(tr))


def load_sweep(root, last):
    """{reading: {condition: [run, ...]}}, readings in the sweep file's order."""
    data = {}
    order = []
    conds = sorted(d for d in os.listdir(root)
                   if os.path.isdir(os.path.join(root, d)) and d != "logs" and "." in d)
    cmds = os.path.join(root, "commands.txt")
    if os.path.exists(cmds):
        text = open(cmds).read()
        conds.sort(key=lambda c: text.find("/%s/seed-" % c) if ("/%s/seed-" % c) in text else 1e18)
    for c in conds:
        reading, cond = c.rsplit(".", 1)
        if reading not in order:
            order.append(reading)
        runs = []
        for s in sorted(os.listdir(os.path.join(root, c))):
            r = load_run(os.path.join(root, c, s), last)
            if r:
                r["seed"] = s
                runs.append(r)
        data.setdefault(reading, {})[cond] = runs
    return order, data


def pct(v):
    return "-" if v != v else "%.1f" % (100 * v)


def cell(vals, ci):
    m, lo, hi = mean_ci(vals)
    if m != m:
        return "-"
    if ci and lo == lo:
        return "%.1f [%.1f, %.1f]" % (100 * m, 100 * lo, 100 * hi)
    return "%.1f" % (100 * m)


def main():
    args = sys.argv[1:]
    last = 500
    out_csv = None
    ci = False
    if "--last" in args:
        i = args.index("--last")
        last = int(args[i + 1])
        del args[i:i + 2]
    if "--csv" in args:
        i = args.index("--csv")
        out_csv = args[i + 1]
        del args[i:i + 2]
    out_dat = None
    if "--dat" in args:
        i = args.index("--dat")
        out_dat = args[i + 1]
        del args[i:i + 2]
    dat_blocks = []
    if "--ci" in args:
        args.remove("--ci")
        ci = True
    compact = "--compact" in args
    if compact:
        args.remove("--compact")
    rows_csv = []
    for root in args:
        order, data = load_sweep(root, last)
        cps = sorted({cp for rd in data.values() for runs in rd.values() for r in runs
                      for cp in r["ev"]})
        print("\n### %s\n" % os.path.basename(os.path.normpath(root)))
        if compact and cps:
            a, z = cps[0], cps[-1]
            head = ["reading", "adv @%d" % a, "adv @%d" % z, "simple @%d" % a, "simple @%d" % z,
                    "noform @%d" % z, "adv - simple @%d" % a, "adv - simple @%d" % z,
                    "adv - noform @%d" % z]
            print("| " + " | ".join(head) + " |")
            print("|---|" + "---:|" * (len(head) - 1))
            for reading in order:
                rd = data[reading]

                def ev(c, cp):
                    return [r["ev"].get(cp, float("nan")) for r in rd.get(c, [])]

                def d(x, y, cp):
                    rx = {r["seed"]: r["ev"].get(cp, float("nan")) for r in rd.get(x, [])}
                    ry = {r["seed"]: r["ev"].get(cp, float("nan")) for r in rd.get(y, [])}
                    return cell([rx[k] - ry[k] for k in rx if k in ry], ci)
                print("| " + " | ".join([reading, cell(ev("advanced", a), ci), cell(ev("advanced", z), ci),
                                         cell(ev("simple", a), ci), cell(ev("simple", z), ci),
                                         cell(ev("noform", z), ci), d("advanced", "simple", a),
                                         d("advanced", "simple", z), d("advanced", "noform", z)]) + " |")
            continue
        head = ["reading", "seeds"]
        for c in ("advanced", "simple", "noform"):
            head += ["%s eval@%d" % (c, cp) for cp in cps]
            head.append("%s train last %d" % (c, last))
        head += ["adv-simple @%d" % cps[0], "adv-simple @%d" % cps[-1],
                 "adv-noform @%d" % cps[-1]] if cps else []
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for reading in order:
            rd = data[reading]
            seeds = min(len(rd.get(c, [])) for c in ("advanced", "simple", "noform") if c in rd)
            line = [reading, str(seeds)]
            for c in ("advanced", "simple", "noform"):
                runs = rd.get(c, [])
                for cp in cps:
                    vals = [r["ev"].get(cp, float("nan")) for r in runs]
                    line.append(cell(vals, ci))
                    for r in runs:
                        rows_csv.append([os.path.basename(os.path.normpath(root)), reading, c,
                                         r["seed"], cp, r["ev"].get(cp, ""), r["last"]])
                line.append(cell([r["last"] for r in runs], False))

            def diff(a, b, cp):
                # Paired by seed (same start positions in every condition of a seed).
                ra = {r["seed"]: r["ev"].get(cp, float("nan")) for r in rd.get(a, [])}
                rb = {r["seed"]: r["ev"].get(cp, float("nan")) for r in rd.get(b, [])}
                return cell([ra[s] - rb[s] for s in ra if s in rb], ci)
            if cps:
                line += [diff("advanced", "simple", cps[0]), diff("advanced", "simple", cps[-1]),
                         diff("advanced", "noform", cps[-1])]
            print("| " + " | ".join(line) + " |")
            if cps:
                means = [mean_ci([r["ev"].get(cps[-1], float("nan")) for r in rd.get(c, [])])[0]
                         for c in ("advanced", "simple", "noform")]
                dat_blocks.append((os.path.basename(os.path.normpath(root)), reading, means))
    if out_dat:
        with open(out_dat, "w") as f:
            last_sweep = None
            for sweep, reading, means in dat_blocks:
                if sweep != last_sweep:
                    if last_sweep is not None:
                        f.write("\n\n")
                    f.write("# %s: reading advanced simple noform (eval rate, last checkpoint)\n" % sweep)
                    last_sweep = sweep
                f.write('"%s" %s\n' % (reading, " ".join("%.4f" % m if m == m else "NaN" for m in means)))
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["sweep", "reading", "condition", "seed", "checkpoint", "eval_rate",
                        "train_rate_last"])
            w.writerows(rows_csv)


if __name__ == "__main__":
    main()
