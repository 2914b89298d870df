#!/usr/bin/env python3
"""Plots of `softgrasp bench planner` (docs/bench/planner.md).

Usage: plot_planner_bench.py DIR [DIR ...] [--targets N]
       plot_planner_bench.py --merge OUT PART_DIR [PART_DIR ...]

For every run in DIR (files <scene>_<k>arm_<source>_histories.csv and
..._summary.json, as the bench writes them):
  <run>_curves.png   per-candidate feature-error curves e_f(step) of the first
                     N targets (default 2), as the paper's Figs. 9-10: every
                     candidate (or pair) in grey, the planner's choice (and
                     the secant planner's), the distance baseline's and the
                     oracle's best highlighted.
and once per DIR:
  comparison.png     the comparison bars, as the paper's Fig. 11: mean
                     terminal e_f of the planner (rest and secant), the
                     distance baseline and the oracle per run (log scale),
                     and the planners' agreement with the oracle / regret
                     <= 1.05 share.

  summary_all.txt    the summary table of every run in DIR, recomputed from
                     the per-target CSVs (same definitions as the C++
                     summary; also covers merged runs).

--merge OUT PART...: a run split with --first-trial into several --out
directories is joined into OUT (per-target and history CSVs concatenated,
sorted by trial; <run>_summary.json recomputed from the joined CSV), then
plotted as above.

Needs matplotlib (Debian: python3-matplotlib). Exits 2 if it is missing
(--merge works without it).
"""

import csv
import glob
import json
import os
import sys

import math

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None


def percentile(values, p):
    """Nearest-rank percentile, as the C++ summary."""
    if not values:
        return 0.0
    v = sorted(values)
    rank = min(max(math.ceil(p * len(v)), 1), len(v))
    return v[rank - 1]


def summarize_csv(path, requested=None):
    """The BenchSummary of a per-target CSV (bench_report.cpp's definitions)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    label = os.path.basename(path)[:-len(".csv")]
    n = len(rows)
    s = {"label": label, "trials": n, "requested_trials": requested or n,
         "source": rows[0]["source"] if rows else "", "arms": int(rows[0]["arms"]) if rows else 0}
    if not n:
        return s
    share = lambda pred: sum(1 for r in rows if pred(r)) / n
    s["planner_oracle_agreement"] = share(lambda r: r["planner"] == r["oracle"])
    s["planner_forced_agreement"] = share(lambda r: r["planner"] == r["forced"])
    s["distance_oracle_agreement"] = share(lambda r: r["distance"] == r["oracle"])
    s["distance_forced_agreement"] = share(lambda r: r["distance"] == r["forced"])
    s["oracle_forced_agreement"] = share(lambda r: r["oracle"] == r["forced"])
    pr = [float(r["planner_regret"]) for r in rows]
    dr = [float(r["distance_regret"]) for r in rows]
    s["planner_regret_within_5pct"] = sum(1 for x in pr if x <= 1.05) / n
    s["distance_regret_within_5pct"] = sum(1 for x in dr if x <= 1.05) / n
    s["planner_regret_median"], s["planner_regret_p95"] = percentile(pr, 0.5), percentile(pr, 0.95)
    s["distance_regret_median"], s["distance_regret_p95"] = percentile(dr, 0.5), percentile(dr, 0.95)
    for who in ("planner", "distance", "oracle"):
        s[f"{who}_mean_error_m2"] = sum(float(r[f"{who}_ef"]) for r in rows) / n
    d = s["distance_mean_error_m2"]
    s["reduction_over_distance"] = 1 - s["planner_mean_error_m2"] / d if d > 0 else 0.0
    s["oracle_reduction_over_distance"] = 1 - s["oracle_mean_error_m2"] / d if d > 0 else 0.0
    plan = [float(r["planning_ms"]) for r in rows]
    s["planning_ms_median"], s["planning_ms_p99"] = percentile(plan, 0.5), percentile(plan, 0.99)
    if rows and "planning_cpu_ms" in rows[0]:
        cpu = [float(r["planning_cpu_ms"]) for r in rows]
        s["planning_cpu_ms_median"], s["planning_cpu_ms_p99"] = percentile(cpu, 0.5), percentile(cpu, 0.99)
    s["oracle_ms_median"] = percentile([float(r["oracle_ms"]) for r in rows], 0.5)
    s["target_ms_median"] = percentile([float(r["target_ms"]) for r in rows], 0.5)
    s["failed_runs"] = sum(int(r["failed_runs"]) for r in rows)
    s["force_retries"] = sum(int(r["retries"]) for r in rows)
    s["motion_cuts"] = sum(int(r.get("motion_cuts") or 0) for r in rows)
    # The refined planner (CSVs from before it existed, or --refine-count 0, have none).
    if all(r.get("refined") for r in rows):
        s["refined_oracle_agreement"] = share(lambda r: r["refined"] == r["oracle"])
        s["refined_mean_error_m2"] = sum(float(r["refined_ef"]) for r in rows) / n
        s["refined_reduction_over_distance"] = 1 - s["refined_mean_error_m2"] / d if d > 0 else 0.0
    # The secant planner (older CSVs have none).
    if all(r.get("secant") for r in rows):
        s["secant_oracle_agreement"] = share(lambda r: r["secant"] == r["oracle"])
        s["secant_forced_agreement"] = share(lambda r: r["secant"] == r["forced"])
        s["secant_mean_error_m2"] = sum(float(r["secant_ef"]) for r in rows) / n
        s["secant_reduction_over_distance"] = 1 - s["secant_mean_error_m2"] / d if d > 0 else 0.0
        sec = [float(r["secant_planning_cpu_ms"]) for r in rows]
        s["secant_planning_cpu_ms_median"], s["secant_planning_cpu_ms_p99"] = percentile(sec, 0.5), percentile(sec, 0.99)
        s["secant_fallbacks"] = sum(int(r["secant_fallback"]) for r in rows)
    return s


def summary_table(summaries):
    head = (f"{'run':<26} {'N':>7} {'agr.orc':>8} {'agr.frc':>8} {'reg<=1.05':>9} {'dist.orc':>8} "
            f"{'regret.md':>9} {'regret.95':>9} {'red.dist':>8} {'red.orc':>8} {'agr.ref':>8} {'red.ref':>8} "
            f"{'agr.sec':>8} {'red.sec':>8} {'plan.md':>9} {'plan.p99':>9} "
            f"{'cpu.md':>9} {'sec.cpu.md':>10} {'oracle.md':>10}\n")
    out = head
    for s in summaries:
        if not s.get("trials"):
            continue
        ref = lambda key: f"{100 * s[key]:>7.1f}%" if key in s else f"{'-':>8}"
        sec_cpu = f"{s['secant_planning_cpu_ms_median']:.1f}ms" if "secant_planning_cpu_ms_median" in s else "-"
        n = str(s["trials"]) if s["trials"] == s.get("requested_trials", s["trials"]) else \
            f"{s['trials']}/{s['requested_trials']}"
        out += (f"{s['label']:<26} {n:>7} {100 * s['planner_oracle_agreement']:>7.1f}% "
                f"{100 * s['planner_forced_agreement']:>7.1f}% {100 * s['planner_regret_within_5pct']:>8.1f}% "
                f"{100 * s['distance_oracle_agreement']:>7.1f}% {s['planner_regret_median']:>9.3f} "
                f"{s['planner_regret_p95']:>9.3f} {100 * s['reduction_over_distance']:>7.1f}% "
                f"{100 * s['oracle_reduction_over_distance']:>7.1f}% {ref('refined_oracle_agreement')} "
                f"{ref('refined_reduction_over_distance')} {ref('secant_oracle_agreement')} "
                f"{ref('secant_reduction_over_distance')} {s['planning_ms_median']:>7.3f}ms "
                f"{s['planning_ms_p99']:>7.3f}ms {s.get('planning_cpu_ms_median', float('nan')):>7.3f}ms "
                f"{sec_cpu:>10} {s['oracle_ms_median']:>8.0f}ms\n")
    return out


def merge(out_dir, parts):
    os.makedirs(out_dir, exist_ok=True)
    labels = set()
    for p in parts:
        for f in glob.glob(os.path.join(p, "*_summary.json")):
            labels.add(os.path.basename(f)[:-len("_summary.json")])
    for label in sorted(labels):
        requested = 0
        for suffix, key in ((".csv", "trial"), ("_histories.csv", "trial")):
            header, rows = None, []
            for p in parts:
                path = os.path.join(p, label + suffix)
                if not os.path.exists(path):
                    continue
                with open(path, newline="") as f:
                    lines = f.read().splitlines()
                header = header or lines[0]
                rows += [ln for ln in lines[1:] if ln]
            rows.sort(key=lambda ln: int(ln.split(",", 1)[0]))  # stable: keeps each trial's order
            with open(os.path.join(out_dir, label + suffix), "w") as f:
                f.write(header + "\n" + "".join(ln + "\n" for ln in rows))
        for p in parts:
            path = os.path.join(p, label + "_summary.json")
            if os.path.exists(path):
                with open(path) as f:
                    j = json.load(f)
                requested += j.get("requested_trials", j["trials"])
        s = summarize_csv(os.path.join(out_dir, label + ".csv"), requested)
        with open(os.path.join(out_dir, label + "_summary.json"), "w") as f:
            json.dump(s, f)
            f.write("\n")
        print(f"plot_planner_bench.py: merged {label}: {s['trials']} targets into {out_dir}")


def read_histories(path):
    """{trial: {nodes: {"steps": [...], "errors": [...], flags}}} in file order."""
    trials = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t = trials.setdefault(int(row["trial"]), {})
            c = t.setdefault(row["nodes"], {"steps": [], "errors": [],
                                            "planner": row["planner"] == "1",
                                            "distance": row["distance"] == "1",
                                            "oracle": row["oracle"] == "1",
                                            "forced": row["forced"] == "1",
                                            "secant": row.get("secant") == "1"})
            c["steps"].append(int(row["step"]))
            c["errors"].append(max(float(row["error"]), 1e-16))
    return trials


def plot_curves(hist_path, out_path, max_targets):
    trials = read_histories(hist_path)
    if not trials:
        return False
    shown = sorted(trials)[:max_targets]
    fig, axes = plt.subplots(1, len(shown), figsize=(6.5 * len(shown), 4.6), squeeze=False)
    label = os.path.basename(hist_path).replace("_histories.csv", "")
    for ax, trial in zip(axes[0], shown):
        cands = trials[trial]
        many = len(cands) > 30
        for nodes, c in cands.items():
            if not (c["planner"] or c["distance"] or c["oracle"] or c.get("secant")):
                ax.plot(c["steps"], c["errors"], color="0.6", lw=0.6 if many else 1.0,
                        alpha=0.35 if many else 0.8, label=None if many else nodes)
        # Highlighted last so they are on top; one entry may be several roles.
        styles = [("distance", "tab:red", "--", "distance"), ("oracle", "tab:green", "-", "oracle best"),
                  ("secant", "tab:orange", ":", "secant planner"), ("planner", "tab:blue", "-", "planner")]
        for role, colour, ls, name in styles:
            for nodes, c in cands.items():
                if c.get(role):
                    forced = " (forced)" if c["forced"] else ""
                    ax.plot(c["steps"], c["errors"], color=colour, ls=ls, lw=2.2 if role == "planner" else 1.8,
                            label=f"{name}: {nodes}{forced}")
        ax.set_yscale("log")
        ax.set_xlabel("control step")
        ax.set_ylabel("feature error e_f (m²)")
        ax.set_title(f"{label}, target {trial}: {len(cands)} closed loops")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7 if many else 6, ncol=1 if many else 2, loc="upper right")
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return True


def plot_comparison(summaries, out_path):
    if not summaries:
        return False
    labels = [s["label"] for s in summaries]
    x = range(len(summaries))
    series = [("planner_mean_error_m2", "planner (rest)", "tab:blue"),
              ("secant_mean_error_m2", "planner (secant)", "tab:orange"),
              ("distance_mean_error_m2", "distance-based", "tab:red"),
              ("oracle_mean_error_m2", "oracle (best of all)", "tab:green")]
    series = [t for t in series if all(t[0] in s for s in summaries)]
    w = 0.8 / len(series)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(max(8.0, 2.2 * len(summaries) + 4), 4.8))
    for i, (key, name, colour) in enumerate(series):
        ax1.bar([k + (i - (len(series) - 1) / 2) * w for k in x], [max(s[key], 1e-16) for s in summaries], w,
                label=name, color=colour)
    ax1.set_yscale("log")
    ax1.set_xticks(list(x))
    ax1.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
    ax1.set_ylabel("mean terminal feature error e_f (m²)")
    ax1.set_title("closed-loop terminal error (Fig. 11)")
    ax1.legend(fontsize=8)
    ax1.grid(True, axis="y", which="both", alpha=0.3)
    for k, s in enumerate(summaries):
        ax1.annotate(f"{-100 * s['reduction_over_distance']:+.0f}%",
                     (k - (len(series) - 1) / 2 * w, max(s["planner_mean_error_m2"], 1e-16)),
                     ha="center", va="bottom", fontsize=7)
    shares = [("planner_oracle_agreement", "top-1 = oracle", "tab:blue"),
              ("secant_oracle_agreement", "secant top-1 = oracle", "tab:orange"),
              ("refined_oracle_agreement", "refined top-1 = oracle", "tab:purple"),
              ("planner_regret_within_5pct", "regret <= 1.05", "tab:cyan"),
              ("distance_oracle_agreement", "distance top-1 = oracle", "tab:red")]
    shares = [t for t in shares if any(t[0] in s for s in summaries)]
    w2 = 0.8 / len(shares)
    for i, (key, name, colour) in enumerate(shares):
        ax2.bar([k + (i - (len(shares) - 1) / 2) * w2 for k in x], [100 * s.get(key, 0.0) for s in summaries], w2,
                label=name, color=colour)
    ax2.set_xticks(list(x))
    ax2.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
    ax2.set_ylim(0, 105)
    ax2.set_ylabel("% of targets")
    ax2.set_title("agreement with the exhaustive oracle")
    ax2.legend(fontsize=8, loc="lower right")
    ax2.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return True


def main(argv):
    if argv and argv[0] == "--merge":
        if len(argv) < 3:
            print(__doc__, file=sys.stderr)
            return 2
        merge(argv[1], argv[2:])
        argv = [argv[1]]
    dirs = []
    max_targets = 2
    i = 0
    while i < len(argv):
        if argv[i] == "--targets":
            max_targets = int(argv[i + 1])
            i += 2
            continue
        dirs.append(argv[i])
        i += 1
    if not dirs:
        print(__doc__, file=sys.stderr)
        return 2
    for d in dirs:
        runs = sorted(glob.glob(os.path.join(d, "*_summary.json")))
        table = []
        for path in runs:
            with open(path) as f:
                requested = json.load(f).get("requested_trials")
            table.append(summarize_csv(path.replace("_summary.json", ".csv"), requested))
        with open(os.path.join(d, "summary_all.txt"), "w") as f:
            f.write(summary_table(table))
    if plt is None:
        print("plot_planner_bench.py: matplotlib is missing (Debian: apt-get install python3-matplotlib)",
              file=sys.stderr)
        return 2
    for d in dirs:
        written = []
        for hist in sorted(glob.glob(os.path.join(d, "*_histories.csv"))):
            out = hist.replace("_histories.csv", "_curves.png")
            if plot_curves(hist, out, max_targets):
                written.append(out)
        summaries = []
        for path in sorted(glob.glob(os.path.join(d, "*_summary.json"))):
            with open(path) as f:
                summaries.append(json.load(f))
        out = os.path.join(d, "comparison.png")
        if plot_comparison(summaries, out):
            written.append(out)
        for w in written:
            print(f"plot_planner_bench.py: wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
