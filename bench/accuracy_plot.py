#!/usr/bin/python3
"""What accuracy costs in time, in one table and one figure: merges the CSV files of
bench_stiff_accuracy (affine, direct, iterative) and bench_probe_accuracy (DEM probes) measured on
the same checkpoint, and draws error against wall time, log-log, one series per method.

    bench/accuracy_plot.py stiff.csv probes.csv [--png accuracy.png] [--md accuracy.md] [--title TEXT]

The Markdown (with the figure linked) can be dropped into a pipeline run as DIR/accuracy.md; the
report includes it (`granstiff pipeline ... --report-only` rewrites the report).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(paths):
    rows = []
    for p in paths:
        try:
            with open(p, newline="") as f:
                for r in csv.DictReader(f):
                    rows.append({"method": r["method"], "setting": r["setting"], "seconds": float(r["seconds"]),
                                 "error": float(r["error"]), "symmetry_error": float(r.get("symmetry_error") or 0)})
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"accuracy_plot: {p}: {e}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--png", default="accuracy.png")
    ap.add_argument("--md")
    ap.add_argument("--title", default="What accuracy costs in time")
    a = ap.parse_args()
    rows = read(a.csv)
    methods = list(dict.fromkeys(r["method"] for r in rows))
    floor = 1e-16  # an exact reference has error 0: drawn at the floor
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for m in methods:
        pts = sorted((r["seconds"], max(r["error"], floor)) for r in rows if r["method"] == m)
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o", ms=4, alpha=0.8, label=m)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel(r"error $\|A - A_{ref}\| / \|A_{ref}\|$  [1]")
    ax.set_title(a.title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.png + ".tmp.png", dpi=120)
    os.replace(a.png + ".tmp.png", a.png)
    print(a.png)
    if a.md:
        lines = [f"{a.title}: error against the direct static solve, and wall time ({', '.join(a.csv)}).", "",
                 f"![error against time]({os.path.basename(a.png)})", "",
                 "| method | setting | wall s | error | error in symmetry defect |", "|---|---|---|---|---|"]
        for m in methods:
            for r in sorted((r for r in rows if r["method"] == m), key=lambda r: r["seconds"]):
                lines.append(f"| {m} | {r['setting']} | {r['seconds']:.3g} | {r['error']:.2e} | {r['symmetry_error']:.2e} |")
        with open(a.md + ".tmp", "w") as f:
            f.write("\n".join(lines) + "\n")
        os.replace(a.md + ".tmp", a.md)
        print(a.md)


if __name__ == "__main__":
    main()
