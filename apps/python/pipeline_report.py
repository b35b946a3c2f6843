#!/usr/bin/python3
"""The report of a `granstiff pipeline` run (called by the pipeline as granstiff_pipeline_report.py DIR).

Reads DIR/pipeline.json (setup, timings) and DIR/results.csv (one row per seed x star point x case),
draws the figures into DIR/figures/ (the path figures by granstiff_plot_run.py of the first seed) and
writes DIR/report.md. Statistics across seeds: mean and sample standard deviation (ddof = 1) of each
quantity over the K packings; the standard error of a mean is SD / sqrt(K).
"""
import csv
import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CONSTANTS = ["A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"]
MAIN_CASES = ["frozen", "frozen_geometric_off", "sliding_loading", "sliding_loading_consistent", "sliding_unloading"]
CASE_TEXT = {
    "frozen": "frozen (mu = 1, every contact sticks; prestress terms on)",
    "frozen_geometric_off": "frozen, prestress terms off",
    "sliding_loading": "mu of the scene, loading: every contact at the cap keeps sliding, in every strain column "
                       "(the reference study's loading tangent; one factorisation)",
    "sliding_loading_consistent": "mu of the scene, loading, active set iterated per strain column (`--consistent`): "
                                  "each column is the one-sided tangent of its own increment",
    "sliding_unloading": "mu of the scene, unloading (contacts at the cap stick; no active-set iteration)",
    "probe_mu1_loading": "DEM probes, mu = 1, loading",
    "probe_loading": "DEM probes, mu of the scene, loading",
}
STYLE = {
    "frozen": dict(color="tab:blue", marker="o"),
    "frozen_geometric_off": dict(color="tab:cyan", marker="s", ls="--"),
    "sliding_loading": dict(color="tab:red", marker="^"),
    "sliding_loading_consistent": dict(color="tab:orange", marker="D", ls="-."),
    "sliding_unloading": dict(color="tab:green", marker="v"),
    "probe_mu1_loading": dict(color="navy", marker="x", ls=":"),
    "probe_loading": dict(color="darkred", marker="+", ls=":"),
}
# Two-sided 95% quantiles of Student's t for 1..10 degrees of freedom (then ~1.96).
T95 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26, 10: 2.23}


def fail(msg):
    print(f"granstiff pipeline: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read_rows(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e}")
    for r in rows:
        for k, v in r.items():
            if k not in ("case", "method", "contacts", "direction"):
                r[k] = float(v)
    return rows


def stats(values):
    v = np.asarray(values, dtype=float)
    mean = float(v.mean())
    sd = float(v.std(ddof=1)) if len(v) > 1 else float("nan")
    return mean, sd, (sd / math.sqrt(len(v)) if len(v) > 1 else float("nan"))


def group(rows, case, star):
    return [r for r in rows if r["case"] == case and int(r["star_index"]) == star]


def gpa(mean, sd):
    if math.isnan(sd):
        return f"{mean / 1e9:.4g}"
    return f"{mean / 1e9:.4g} ± {sd / 1e9:.2g}"


def sci(x):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2e}"


def star_list(rows):
    stars = sorted({int(r["star_index"]) for r in rows})
    gphi = {s: stats([r["gamma_over_phi0"] for r in rows if int(r["star_index"]) == s])[0] for s in stars}
    return stars, gphi


def path_figures(run, out_dir, fig_dir):
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "granstiff_plot_run.py")
    first = os.path.join(out_dir, run["seeds"][0]["dir"])
    if not os.path.exists(script):
        return [], f"the path figures were not drawn: {script} is missing"
    p = subprocess.run([sys.executable, script, first, "--out", fig_dir], capture_output=True, text=True)
    if p.returncode != 0:
        return [], f"the path figures were not drawn: {p.stderr.strip()}"
    names = ["path_q.png", "path_k.png", "path_p.png", "path_quasistatic.png"]
    return [n for n in names if os.path.exists(os.path.join(fig_dir, n))], ""


def plot_constants(rows, cases, stars, gphi, path):
    fig, axes = plt.subplots(2, 4, figsize=(15, 7))
    for ax, name in zip(axes.flat, CONSTANTS):
        for case in cases:
            x, y, e = [], [], []
            for s in stars:
                g = group(rows, case, s)
                if not g:
                    continue
                m, sd, _ = stats([r[name] for r in g])
                x.append(gphi[s])
                y.append(m / 1e9)
                e.append(0 if math.isnan(sd) else sd / 1e9)
            if x:
                ax.errorbar(x, y, yerr=e, capsize=3, ms=4, label=case, **STYLE.get(case, {}))
        ax.set_title(name)
        ax.set_xlabel("γ/Φ0")
        ax.set_ylabel("GPa")
        ax.set_xscale("symlog", linthresh=0.05)
        ax.grid(alpha=0.3)
    axes.flat[-1].axis("off")
    axes.flat[-2].legend(loc="center left", bbox_to_anchor=(1.05, 0.5), fontsize=8)
    fig.suptitle("TI constants against γ/Φ0 (mean ± SD over seeds)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_a1133_a3311(rows, stars, gphi, path):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for case, ls in (("sliding_loading", "-"), ("sliding_loading_consistent", "-."), ("frozen", "--"),
                     ("sliding_unloading", ":")):
        for name, mk in (("A1133", "o"), ("A3311", "s")):
            x, y, e = [], [], []
            for s in stars:
                g = group(rows, case, s)
                if g:
                    m, sd, _ = stats([r[name] for r in g])
                    x.append(gphi[s])
                    y.append(m / 1e9)
                    e.append(0 if math.isnan(sd) else sd / 1e9)
            if x:
                ax1.errorbar(x, y, yerr=e, capsize=3, ls=ls, marker=mk, ms=4, color=STYLE[case]["color"],
                             label=f"{name} {case}")
        x, y, e = [], [], []
        for s in stars:
            g = group(rows, case, s)
            if g:
                m, _, se = stats([(r["A1133"] - r["A3311"]) / r["A1133"] for r in g])
                x.append(gphi[s])
                y.append(m)
                e.append(0 if math.isnan(se) else se)
        if x:
            ax2.errorbar(x, y, yerr=e, capsize=3, ls=ls, marker="o", ms=4, color=STYLE[case]["color"], label=case)
    ax1.set_xlabel("γ/Φ0")
    ax1.set_ylabel("GPa")
    ax1.set_title("A1133 and A3311 (mean ± SD over seeds)")
    ax1.legend(fontsize=7)
    ax2.axhline(0, color="k", lw=0.8)
    ax2.set_xlabel("γ/Φ0")
    ax2.set_title("(A1133 − A3311)/A1133, paired per seed (mean ± SE)")
    ax2.legend(fontsize=7)
    for ax in (ax1, ax2):
        ax.set_xscale("symlog", linthresh=0.05)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_defect(rows, cases, stars, gphi, path):
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for case in cases:
        x, y, lo, hi = [], [], [], []
        for s in stars:
            g = [max(r["major_symmetry_defect"], 1e-17) for r in group(rows, case, s)]
            if g:
                x.append(gphi[s])
                y.append(float(np.mean(g)))
                lo.append(min(g))
                hi.append(max(g))
        if x:
            ax.errorbar(x, y, yerr=[np.array(y) - lo, np.array(hi) - y], capsize=3, label=case, ms=4,
                        **STYLE.get(case, {}))
    ax.set_yscale("log")
    ax.set_xscale("symlog", linthresh=0.05)
    ax.set_xlabel("γ/Φ0")
    ax.set_ylabel("‖A_ijkl − A_klij‖ / ‖A‖")
    ax.set_title("Major-symmetry defect (mean, range over seeds)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def tolerance_cases(rows, run):
    """(tolerance, case name) of the sliding-loading solves, in increasing tolerance (0 = flags)."""
    out = {}
    for c in run["cases"]:
        if c["contacts"] == "sliding" and c["direction"] == "loading" and c["name"] != "sliding_loading_consistent":
            out[c["cap_tolerance"]] = c["name"]
    return sorted(out.items())


def plot_tolerance(rows, run, stars, gphi, path):
    tcs = tolerance_cases(rows, run)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for tol, case in tcs:
        x, d, n = [], [], []
        for s in stars:
            g = group(rows, case, s)
            if g:
                x.append(gphi[s])
                d.append(stats([(r["A1133"] - r["A3311"]) / r["A1133"] for r in g])[0])
                n.append(stats([r["n_sliding"] / max(r["n_active_contacts"], 1) for r in g])[0])
        label = "flags only" if tol == 0 else f"tol {tol:g}"
        ax1.plot(x, d, marker="o", ms=4, label=label)
        ax2.plot(x, n, marker="o", ms=4, label=label)
    ax1.set_title("sliding loading: (A1133 − A3311)/A1133 (mean over seeds)")
    ax2.set_title("fraction of active contacts assumed sliding")
    for ax in (ax1, ax2):
        ax.set_xlabel("γ/Φ0")
        ax.set_xscale("symlog", linthresh=0.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def claim_sections(rows, run, stars, gphi):
    """The reference study's qualitative claims, checked, in words with numbers."""
    K = len(run["seeds"])
    lines = []
    # 1. mu = 1: major symmetry, five constants.
    lines.append("### μ = 1 (frozen): major symmetry and five constants?")
    lines.append("")
    lines.append("| star | γ/Φ0 | defect, prestress on: mean (max) | defect, prestress off: mean (max) | "
                 "(A1133 − A3311)/A1133, on | TI distance, on |")
    lines.append("| --- | --- | --- | --- | --- | --- |")
    on_all, off_all, rel_all = [], [], []
    for s in stars:
        on = [r["major_symmetry_defect"] for r in group(rows, "frozen", s)]
        off = [r["major_symmetry_defect"] for r in group(rows, "frozen_geometric_off", s)]
        rel = [(r["A1133"] - r["A3311"]) / r["A1133"] for r in group(rows, "frozen", s)]
        ti = [r["ti_distance"] for r in group(rows, "frozen", s)]
        if not on:
            continue
        on_all += on
        off_all += off
        rel_all += rel
        m, sd, _ = stats(rel)
        lines.append(f"| {s} | {gphi[s]:.3g} | {np.mean(on):.2e} ({max(on):.2e}) | "
                     f"{(np.mean(off) if off else float('nan')):.2e} ({(max(off) if off else float('nan')):.2e}) | "
                     f"{m:+.2e}{'' if math.isnan(sd) else f' ± {sd:.1e}'} | {np.mean(ti):.2e} |")
    lines.append("")
    if on_all:
        lines.append(
            f"**Result.** With every contact sticking, the major-symmetry defect ‖A_ijkl − A_klij‖/‖A‖ is at most "
            f"{max(off_all) if off_all else float('nan'):.1e} without the prestress terms (K symmetric: A is "
            f"symmetric to round-off) and at most {max(on_all):.1e} (mean {np.mean(on_all):.1e}) with them — the "
            f"carried tangential force is not derived from a potential, so the prestress terms make A slightly "
            f"non-symmetric, by about the ratio of contact forces to contact stiffnesses times the strain scale. "
            f"The sixth constant differs from A1133 by at most {max(abs(x) for x in rel_all):.1e} relative. "
            + ("Within that accuracy A has major symmetry and five transversely isotropic constants describe it, "
               "as the reference study says"
               if max(on_all) < 1e-2 and max(abs(x) for x in rel_all) < 1e-2 else
               "That is NOT small: this run does not support the reference study's claim of major symmetry at "
               "mu = 1")
            + " (the TI distance, the part of A that is not transversely isotropic at all, is the finite-size "
              "anisotropy of one packing).")
    lines.append("")
    # 2. mu = 0.4 loading: A1133 != A3311 beyond the scatter (kept sliding; then iterated, if run).
    for case in ("sliding_loading", "sliding_loading_consistent"):
        if any(r["case"] == case for r in rows):
            what = ("active set iterated per column" if iterated(run, case) else "contacts at the cap kept sliding")
            lines += loading_claim(rows, case, what, run["friction"], K, stars, gphi)
    lines.append("")
    return lines


def iterated(run, case):
    """Whether `case` iterated the active set (runs before sliding_loading_consistent existed
    iterated their sliding_loading)."""
    return any(c["name"] == case and c.get("consistent") for c in run["cases"])


def loading_claim(rows, case, what, mu, K, stars, gphi):
    """Claim 2 for one sliding-loading case: A1133 - A3311 per packing against the scatter."""
    lines = []
    lines.append(f"### μ = {mu:g}, loading ({what}, `{case}`): A1133 ≠ A3311 beyond the scatter?")
    lines.append("")
    lines.append(f"d = A1133 − A3311 is formed per packing (paired: both come from the same solve), over K = {K} "
                 "packing(s). SD(A1133) is the packing-to-packing standard deviation of A1133 itself — the scatter "
                 "one packing has; SE(d) = SD(d)/√K is the standard error of the mean difference; t = mean(d)/SE(d) "
                 "is compared with Student's 95% quantile for K − 1 degrees of freedom.")
    lines.append("")
    lines.append("| star | γ/Φ0 | A1133 (GPa) | A3311 (GPa) | d (GPa): mean ± SD | d / A1133 | SE(d) | SD(A1133) | "
                 "t | n sliding | verdict |")
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    verdicts = []
    for s in stars:
        g = group(rows, case, s)
        if not g:
            continue
        a13 = stats([r["A1133"] for r in g])
        a31 = stats([r["A3311"] for r in g])
        d = stats([r["A1133"] - r["A3311"] for r in g])
        ns = stats([r["n_sliding"] for r in g])[0]
        if K > 1 and d[2] > 0:
            t = d[0] / d[2]
            q = T95.get(K - 1, 1.96)
            if abs(t) > q and abs(d[0]) > a13[1]:
                v = "differ, beyond the scatter of one packing"
            elif abs(t) > q:
                v = "differ on average (significant), within one packing's scatter"
            else:
                v = "not distinguishable"
        else:
            t, v = float("nan"), "no scatter estimate (one packing)"
        verdicts.append((s, v, d, a13))
        lines.append(f"| {s} | {gphi[s]:.3g} | {gpa(a13[0], a13[1])} | {gpa(a31[0], a31[1])} | {gpa(d[0], d[1])} | "
                     f"{d[0] / a13[0]:+.2e} | {sci(d[2] / 1e9)} | {sci(a13[1] / 1e9)} | "
                     f"{'–' if math.isnan(t) else f'{t:.1f}'} | {ns:.0f} | {v} |")
    lines.append("")
    sheared = [x for x in verdicts if gphi[x[0]] > 0]
    beyond = [x for x in sheared if x[1].startswith("differ, beyond")]
    signif = [x for x in sheared if x[1].startswith("differ")]
    if K < 2:
        lines.append("**Result.** One packing only: the difference cannot be read against the scatter "
                     "(run with `--seeds K`, K ≥ 3).")
    elif sheared:
        lines.append(
            f"**Result.** At {len(signif)} of the {len(sheared)} sheared star points (γ > 0) the mean of "
            f"A1133 − A3311 is significantly non-zero at 95% over {K} packings, and at {len(beyond)} of them it "
            f"exceeds the packing-to-packing SD of A1133 as well. "
            + (f"This agrees with the reference study's claim (A1133 ≠ A3311 in loading with μ = {mu:g})."
               if len(beyond) == len(sheared) else
               "The reference study claims A1133 ≠ A3311 beyond the scatter at every sheared state; this run "
               "supports it only where the table says so, and does not elsewhere.")
        )
        lines.append("")
        lines.append("Largest relative differences: " + ", ".join(
            f"γ/Φ0 = {gphi[s]:.3g}: {d[0] / a13[0]:+.1%}" for s, v, d, a13 in
            sorted(sheared, key=lambda x: -abs(x[2][0] / x[3][0]))[:3]) + ".")
    lines.append("")
    return lines


def constants_table(rows, cases, stars, gphi):
    lines = ["| star | γ/Φ0 | case | A1111 | A3333 | A1122 | A1133 | A3311 | A2323 | A1212 | n const | defect | "
             "TI distance | n sliding |", "| " + " | ".join(["---"] * 14) + " |"]
    for s in stars:
        for case in cases:
            g = group(rows, case, s)
            if not g:
                continue
            cells = [gpa(*stats([r[c] for r in g])[:2]) for c in CONSTANTS]
            nconst = int(round(stats([r["ti_n_constants"] for r in g])[0]))
            lines.append(f"| {s} | {gphi[s]:.3g} | {case} | " + " | ".join(cells) +
                         f" | {nconst} | {stats([r['major_symmetry_defect'] for r in g])[0]:.2e} | "
                         f"{stats([r['ti_distance'] for r in g])[0]:.2e} | "
                         f"{stats([r['n_sliding'] for r in g])[0]:.0f} |")
    return lines


def tolerance_table(rows, run, stars, gphi):
    tcs = tolerance_cases(rows, run)
    head = "| star | γ/Φ0 | " + " | ".join(
        ("flags" if t == 0 else f"tol {t:g}") + ": n sliding, d/A1133, A3333" for t, _ in tcs) + " |"
    lines = [head, "| " + " | ".join(["---"] * (2 + len(tcs))) + " |"]
    for s in stars:
        cells = []
        for _, case in tcs:
            g = group(rows, case, s)
            if not g:
                cells.append("–")
                continue
            n = stats([r["n_sliding"] for r in g])[0]
            d = stats([(r["A1133"] - r["A3311"]) / r["A1133"] for r in g])[0]
            a33 = stats([r["A3333"] for r in g])[0]
            conv = all(r["converged"] for r in g)
            cells.append(f"{n:.0f}, {d:+.2e}, {a33 / 1e9:.4g} GPa{'' if conv else ' (active set not converged)'}")
        lines.append(f"| {s} | {gphi[s]:.3g} | " + " | ".join(cells) + " |")
    return lines


def accuracy_lines(out_dir, run, fig_dir):
    """The pipeline's own accuracy table (DIR/accuracy.csv) as Markdown, with its figure."""
    info = run.get("accuracy")
    path = os.path.join(out_dir, "accuracy.csv")
    if not info or not os.path.exists(path):
        why = info["error"] if info and info.get("error") else "`--accuracy-star -1`, or a run from before the table"
        return [f"Not measured in this run ({why}).", ""]
    try:
        with open(path, newline="") as f:
            rows = [dict(r, seconds=float(r["seconds"]), error=float(r["error"]),
                         symmetry_defect=float(r["symmetry_defect"])) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError) as e:
        fail(f"{path}: {e}")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    floor = 1e-16  # the reference itself has error 0: drawn at the floor
    for m in dict.fromkeys(r["method"] for r in rows):
        pts = [(r["seconds"], max(r["error"], floor)) for r in rows if r["method"] == m]
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o", ms=6, label=m)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("‖A − A_ref‖ / ‖A_ref‖")
    ax.set_title(f"seed {info['seed']}, star {info['star_index']} (γ/Φ0 = {info['gamma_over_phi0']:.3g}), μ = 1")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "accuracy.png"), dpi=80)
    plt.close(fig)
    lines = [f"At star point {info['star_index']} of seed {info['seed']} (`{info['checkpoint']}`, "
             f"γ/Φ0 = {info['gamma_over_phi0']:.3g}), every contact sticking (μ = 1, prestress terms on): each way "
             "granstiff has to get A, as its error against the direct solve and the wall time it took in this run "
             f"(the table took {info['seconds']:.0f} s; `DIR/accuracy.csv`).", "",
             "| method | setting | wall (s) | ‖A − A_ref‖/‖A_ref‖ | symmetry defect | note |",
             "| --- | --- | ---: | ---: | ---: | --- |"]
    for r in rows:
        lines.append(f"| {r['method']} | {r['setting']} | {r['seconds']:.2f} | {r['error']:.1e} | "
                     f"{r['symmetry_defect']:.1e} | {r['note']} |")
    return lines + ["", "![accuracy against time](figures/accuracy.png)", ""]


def consistent_text(run):
    c = run.get("consistent")
    if not c:
        return "not recorded"
    why = {"on": "`--consistent on`", "off": "`--consistent off`"}.get(
        c["mode"], f"`--consistent auto`: on for scenes of at most {c['auto_max_particles']:,} particles")
    return ("run" if c["runs"] else "not run") + f" ({why})"


def timing_lines(rows, run):
    lines = ["| seed | simulation | simulate (s) | reading checkpoints (s) | analysis (s) |", "| --- | --- | --- | --- | --- |"]
    for sj in run["seeds"]:
        lines.append(f"| {sj['seed']} | {sj['simulation']} | {sj['simulate_seconds']:.1f} | "
                     f"{sj.get('read_seconds', 0):.2f} | {sj.get('analyse_seconds', 0):.1f} |")
    lines += ["", "Per case, over all seeds and star points (static solves: the phases of libstiff's solve; "
              "factorisation includes the ordering):", "",
              "| case | runs | median wall (s) | total wall (s) | assembly (s) | factorisation (s) | solves (s) | "
              "factorisations (total) |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in run["cases"]:
        g = [r for r in rows if r["case"] == c["name"]]
        if not g:
            continue
        lines.append(f"| {c['name']} | {len(g)} | {np.median([r['wall_time'] for r in g]):.3f} | "
                     f"{sum(r['wall_time'] for r in g):.1f} | {sum(r['t_assembly'] for r in g):.2f} | "
                     f"{sum(r['t_factorisation'] for r in g):.2f} | {sum(r['t_solves'] for r in g):.2f} | "
                     f"{int(sum(r['solves'] for r in g))} |")
    if run.get("accuracy"):
        a = run["accuracy"]
        lines += ["", f"Accuracy-against-time table (seed {a['seed']}, star {a['star_index']}): {a['seconds']:.1f} s, "
                  "included in that seed's analysis."]
    lines += ["", f"Pipeline before the report: {run['total_seconds_before_report']:.1f} s wall "
              f"({run['threads']} threads)."]
    return lines


def main():
    if len(sys.argv) != 2:
        fail("usage: granstiff_pipeline_report.py DIR")
    out_dir = sys.argv[1]
    try:
        with open(os.path.join(out_dir, "pipeline.json")) as f:
            run = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{out_dir}/pipeline.json: {e}")
    rows = read_rows(os.path.join(out_dir, "results.csv"))
    if not rows:
        fail(f"{out_dir}/results.csv has no rows")
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    stars, gphi = star_list(rows)
    present = {r["case"] for r in rows}
    cases = [c["name"] for c in run["cases"] if c["name"] in present and
             (c["name"] in MAIN_CASES or c["name"].startswith("probe"))]
    plot_constants(rows, cases, stars, gphi, os.path.join(fig_dir, "constants.png"))
    plot_a1133_a3311(rows, stars, gphi, os.path.join(fig_dir, "a1133_a3311.png"))
    plot_defect(rows, cases, stars, gphi, os.path.join(fig_dir, "symmetry_defect.png"))
    plot_tolerance(rows, run, stars, gphi, os.path.join(fig_dir, "cap_tolerance.png"))
    path_figs, path_note = path_figures(run, out_dir, fig_dir)

    K = len(run["seeds"])
    m = run["material"]
    L = [f"# granstiff pipeline report: scene `{run['scene_name']}`", ""]
    L += ["## Setup", "",
          "| | |", "| --- | --- |",
          f"| scene | `{run['scene_name']}` ({run['scene_path']}) |",
          f"| particles | N = {run['n_particles']}, D = {run['diameter'] * 1e3:.3g} mm |",
          f"| material | G = {m['shear_modulus'] / 1e9:.3g} GPa, ν = {m['poisson']}, ρ = {m['density']} kg/m³ |",
          f"| triaxial test | p = {run['pressure'] / 1e3:.4g} kPa held, μ = {run['friction']}, Φ0 = {run['phi0']} |",
          f"| star points | γ/Φ0 = {', '.join(f'{x:g}' for x in run['star_points'])} |",
          f"| seeds | {', '.join(str(s['seed']) for s in run['seeds'])} (K = {K}; one packing per seed in "
          f"seed-<s>/) |",
          f"| software | granstiff {run['version']} (version+git hash) |",
          f"| sliding contacts | flagged by the DEM, or with abs(f_T) ≥ (1 − {run['cap_tolerance']:g}) μ f_N "
          f"(cap tolerance; section \"Sliding contacts\") |",
          f"| active-set iteration (`sliding_loading_consistent`) | {consistent_text(run)} |",
          f"| threads | {run['threads']} |", "",
          "Conventions: SI, tension positive; p = −tr σ/3; γ = −(ε33 − (ε11+ε22)/2)/2 from the isotropic state; "
          "A_ijkl with dσ_ij = A_ijkl dε_kl; axis 3 is the symmetry axis. The constants are those of the closest "
          "transversely isotropic tensor (docs/stiffness.md), in GPa. \"± x\" is the sample standard deviation "
          "over the K packings (the scatter of one packing), unless a column says SE (standard error of a mean, "
          "SD/√K). Major-symmetry defect = ‖A_ijkl − A_klij‖/‖A‖; TI distance = ‖A − A_TI‖/‖A‖.", ""]
    L += ["Cases at every star point:", ""]
    for c in run["cases"]:
        txt = CASE_TEXT.get(c["name"], f"{c['contacts']} {c['direction']}, cap tolerance {c['cap_tolerance']:g}"
                            + (" (flags only)" if c["cap_tolerance"] == 0 else ""))
        if c["name"] == "sliding_loading" and c.get("consistent"):  # a run from before the two cases split
            txt = CASE_TEXT["sliding_loading_consistent"]
        L.append(f"- `{c['name']}`: {txt}")
    L.append("")
    L += ["## The reference study's claims, checked", ""]
    L += claim_sections(rows, run, stars, gphi)
    L += ["## The triaxial path (first seed)", ""]
    if path_figs:
        L += [f"![{n}](figures/{n})" for n in path_figs] + [""]
    else:
        L += [path_note, ""]
    L += ["## Constants per star point and case", "",
          f"Mean ± SD over K = {K} packing(s), GPa.", ""]
    L += constants_table(rows, cases, stars, gphi) + [""]
    L += ["![constants](figures/constants.png)", "", "![A1133 and A3311](figures/a1133_a3311.png)", "",
          "![symmetry defect](figures/symmetry_defect.png)", ""]
    L += ["## Sliding contacts: which contacts count as sliding", "",
          "The DEM flags a contact sliding when its trial tangential force exceeded μ f_N in the last step. After "
          "the relaxation at a star point that flag is noisy: a contact that slid along the path and relaxed to "
          "just below the cap is flagged sticking, though any further loading makes it slide again at once. The "
          "sliding cases therefore also treat as sliding every contact with |f_T| ≥ (1 − tol) μ f_N. In "
          "`sliding_loading` every contact of that set keeps sliding in every strain column, as the reference study "
          "defines loading; in `sliding_loading_consistent` (when run) the active set is iterated per column, so a "
          "contact assumed sliding whose plastic multiplier comes out negative is made to stick, and a contact of "
          "the set assumed sticking that would slide is made to slide; contacts outside the set (below the "
          "tolerance) are never considered. The table shows how the sliding-loading answer depends on the tolerance (mean over seeds; "
          "d = A1133 − A3311):", ""]
    L += tolerance_table(rows, run, stars, gphi) + ["", "![cap tolerance](figures/cap_tolerance.png)", ""]
    L += ["## Accuracy against time (one star point)", ""]
    L += accuracy_lines(out_dir, run, fig_dir)
    L += ["<!-- accuracy hook: the contents of DIR/accuracy.md are included here when the file exists -->"]
    acc = os.path.join(out_dir, "accuracy.md")
    if os.path.exists(acc):
        with open(acc) as f:
            L += ["", f.read().rstrip(), ""]
    else:
        L += ["", "A fuller grid (more tolerances and preconditioners, probe sizes 1e-5 to 1e-7): "
              "`bench/accuracy.sh DIR/seed-<s>/star-<k>.h5 DIR`, which writes `DIR/accuracy.md`; then "
              "`granstiff pipeline [SCENE] --out DIR --report-only` rewrites this report with it (nothing is "
              "re-simulated or re-solved).", ""]
    L += ["## Timing", ""] + timing_lines(rows, run) + [""]
    L += ["## Files", "",
          "- `results.csv`: one row per seed × star point × case (columns in docs/cli.md \"pipeline\").",
          "- `results.h5`: the same table in `/table/<column>`, every tensor in "
          "`/seed-<s>/star-<k>/<case>/{A, A_mandel}` with the full solve report as attribute `report`, and the "
          "run's setup as root attribute `run`.",
          "- `seed-<s>/`: the simulation of each packing (checkpoints star-<k>.h5, history.h5, scene.toml).",
          "- `figures/`: the PNG files above.", ""]
    with open(os.path.join(out_dir, "report.md.tmp"), "w") as f:
        f.write("\n".join(L))
    os.replace(os.path.join(out_dir, "report.md.tmp"), os.path.join(out_dir, "report.md"))


if __name__ == "__main__":
    main()
