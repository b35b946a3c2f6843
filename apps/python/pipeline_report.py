#!/usr/bin/python3
"""The report of a `granstiff pipeline` run (called by the pipeline as granstiff_pipeline_report.py DIR).

Reads DIR/pipeline.json (setup, the cases, timings), DIR/results.csv (one row per seed x star point x
case), DIR/estimates.csv (the theory's estimates beside the solves: one row per seed x star point x case x
estimate) and DIR/verdicts.json (the claims as the pipeline decided them: this script only formats them), draws the figures into DIR/figures/ (the path figures by granstiff_plot_run.py of the first seed) and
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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import granstiff_figure_style as style_of_figures  # noqa: E402

CONSTANTS = ["A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"]
MARKERS = ["o", "s", "^", "D", "v", "x", "+", "P", "*", "<", ">"]
LINES = ["-", "--", "-.", ":"]


def styles(run):
    """A colour and marker per case, in the order pipeline.json lists the cases."""
    return {c["name"]: dict(color=f"C{i % 10}", marker=MARKERS[i % len(MARKERS)]) for i, c in enumerate(run["cases"])}


def main_cases(run):
    return [c for c in run["cases"] if c.get("main", True)]


def num(x):
    """JSON null (NaN or infinity when written) as NaN."""
    return float("nan") if x is None else x


def fail(msg):
    print(f"granstiff pipeline: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read_rows(path, text=("case", "method", "contacts", "direction")):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e}")
    for r in rows:
        for k, v in r.items():
            if k not in text:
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


def plot_constants(rows, cases, stars, gphi, style, path):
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
                ax.errorbar(x, y, yerr=e, capsize=3, ms=4, label=case, **style[case])
        ax.set_title(name)
        ax.set_ylabel("GPa")
        style_of_figures.gamma_axis(ax, gphi.values())
        ax.grid(alpha=0.3)
    axes.flat[-1].axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    axes.flat[-1].legend(handles, labels, loc="center", title="case")
    fig.suptitle("TI constants against γ/Φ0 (mean ± SD over seeds)")
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def plot_a1133_a3311(rows, run, stars, gphi, style, path):
    """The main static solves with the prestress terms on."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    solves = [c["name"] for c in main_cases(run) if c["method"] == "static" and c["geometric"]]
    for k, case in enumerate(solves):
        ls = LINES[k % len(LINES)]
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
                ax1.errorbar(x, y, yerr=e, capsize=3, ls=ls, marker=mk, ms=4, color=style[case]["color"],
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
            ax2.errorbar(x, y, yerr=e, capsize=3, ls=ls, marker="o", ms=4, color=style[case]["color"], label=case)
    ax1.set_ylabel("GPa")
    ax1.set_title("A1133 and A3311 (mean ± SD over seeds)")
    ax1.legend(fontsize=8)
    ax2.axhline(0, color="k", lw=0.8)
    ax2.set_title("(A1133 − A3311)/A1133, paired per seed (mean ± SE)")
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        style_of_figures.gamma_axis(ax, gphi.values())
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def plot_defect(rows, cases, stars, gphi, style, path):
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
                        **style[case])
    ax.set_yscale("log")
    style_of_figures.gamma_axis(ax, gphi.values())
    ax.set_ylabel("‖A_ijkl − A_klij‖ / ‖A‖")
    ax.set_title("Major-symmetry defect (mean, range over seeds)")
    ax.grid(alpha=0.3)
    style_of_figures.legend_beside(fig, ax)
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def tolerance_cases(rows, run):
    """(tolerance, case name) of the sliding-loading solves, in increasing tolerance (0 = flags)."""
    out = {}
    for c in run["cases"]:
        study = c.get("tolerance_study", c["contacts"] == "sliding" and c["direction"] == "loading"
                      and not c["consistent"])
        if study:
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
        style_of_figures.gamma_axis(ax, gphi.values())
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def claim_sections(verdicts, run):
    """The reference study's qualitative claims, as decided by the pipeline (verdicts.json), in words with numbers."""
    if verdicts is None:
        return ["Not decided for this run (no `verdicts.json`: run the pipeline again to decide them).", ""]
    lines = []
    # 1. mu = 1: major symmetry, five constants.
    ms = verdicts["major_symmetry"]
    lines.append("### μ = 1 (frozen): major symmetry and five constants?")
    lines.append("")
    lines.append("| star | γ/Φ0 | defect, prestress on: mean (max) | defect, prestress off: mean (max) | "
                 "(A1133 − A3311)/A1133, on | TI distance, on |")
    lines.append("| --- | --- | --- | --- | --- | --- |")
    for x in ms["stars"]:
        sd = num(x["relative_difference_sd"])
        lines.append(f"| {x['star']} | {x['gamma_over_phi0']:.3g} | {num(x['defect_on_mean']):.2e} "
                     f"({num(x['defect_on_max']):.2e}) | {num(x['defect_off_mean']):.2e} ({num(x['defect_off_max']):.2e}) | "
                     f"{num(x['relative_difference_mean']):+.2e}{'' if math.isnan(sd) else f' ± {sd:.1e}'} | "
                     f"{num(x['ti_distance_mean']):.2e} |")
    lines.append("")
    if ms["stars"]:
        lines.append(
            f"**Result.** With every contact sticking, the major-symmetry defect ‖A_ijkl − A_klij‖/‖A‖ is at most "
            f"{num(ms['defect_off_max']):.1e} without the prestress terms (K symmetric: A is "
            f"symmetric to round-off) and at most {num(ms['defect_on_max']):.1e} (mean {num(ms['defect_on_mean']):.1e}) "
            f"with them — the carried tangential force is not derived from a potential, so the prestress terms make A "
            f"slightly non-symmetric, by about the ratio of contact forces to contact stiffnesses times the strain scale. "
            f"The sixth constant differs from A1133 by at most {num(ms['relative_difference_max']):.1e} relative. "
            + ("Within that accuracy A has major symmetry and five transversely isotropic constants describe it, "
               "as the reference study says"
               if ms["supported"] else
               "That is NOT small: this run does not support the reference study's claim of major symmetry at "
               "mu = 1")
            + " (the TI distance, the part of A that is not transversely isotropic at all, is the finite-size "
              "anisotropy of one packing).")
    lines.append("")
    # 2. mu of the scene, loading: A1133 != A3311 beyond the scatter (kept sliding; then iterated, if run).
    for claim in verdicts["loading"]:
        if claim["stars"]:
            case = claim["case"]
            what = ("active set iterated per column" if iterated(run, case) else "contacts at the cap kept sliding")
            lines += loading_claim(claim, case, what, run["friction"], verdicts["seeds"])
    lines.append("")
    return lines


def iterated(run, case):
    """Whether `case` iterated the active set (runs before sliding_loading_consistent existed
    iterated their sliding_loading)."""
    return any(c["name"] == case and c.get("consistent") for c in run["cases"])


def loading_claim(claim, case, what, mu, K):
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
    for x in claim["stars"]:
        t = num(x["t"])
        lines.append(f"| {x['star']} | {x['gamma_over_phi0']:.3g} | {gpa(x['A1133_mean'], num(x['A1133_sd']))} | "
                     f"{gpa(x['A3311_mean'], num(x['A3311_sd']))} | {gpa(x['d_mean'], num(x['d_sd']))} | "
                     f"{x['d_over_A1133']:+.2e} | {sci(num(x['d_se']) / 1e9)} | {sci(num(x['A1133_sd']) / 1e9)} | "
                     f"{'–' if math.isnan(t) else f'{t:.1f}'} | {x['n_sliding_mean']:.0f} | {x['verdict_text']} |")
    lines.append("")
    n_sheared, n_signif, n_beyond = claim["n_sheared"], claim["n_significant"], claim["n_beyond_scatter"]
    if K < 2:
        lines.append("**Result.** One packing only: the difference cannot be read against the scatter "
                     "(run with `--seeds K`, K ≥ 3).")
    elif n_sheared:
        lines.append(
            f"**Result.** At {n_signif} of the {n_sheared} sheared star points (γ > 0) the mean of "
            f"A1133 − A3311 is significantly non-zero at 95% over {K} packings, and at {n_beyond} of them it "
            f"exceeds the packing-to-packing SD of A1133 as well. "
            + (f"This agrees with the reference study's claim (A1133 ≠ A3311 in loading with μ = {mu:g})."
               if claim["supported"] else
               "The reference study claims A1133 ≠ A3311 beyond the scatter at every sheared state; this run "
               "supports it only where the table says so, and does not elsewhere.")
        )
        lines.append("")
        lines.append("Largest relative differences: " + ", ".join(
            f"γ/Φ0 = {x['gamma_over_phi0']:.3g}: {x['d_over_A1133']:+.1%}" for x in claim["largest"]) + ".")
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
    style_of_figures.legend_beside(fig, ax)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "accuracy.png"), bbox_inches="tight")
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


# The theory's estimates (docs/theory.md), in the order and colours of the report; the full solve in black.
ESTIMATES = ["affine", "pair", "statistical", "closed_form"]
SOURCE_STYLE = {"full solve": dict(color="k", marker="o"), "affine": dict(color="C0", marker="v"),
                "pair": dict(color="C1", marker="^"), "statistical": dict(color="C2", marker="D"),
                "closed_form": dict(color="C4", marker="x"), "DEM probes": dict(color="C3", marker="*")}
# The cases whose A1133 and A3311 the theory figure draws, with the DEM probes of the same friction.
THEORY_PANELS = [("frozen", "probe_mu1_loading", "μ = 1 (frozen)"), ("sliding_loading", "probe_loading", None)]


def theory_series(rows, est, case, probes, stars, gphi):
    """(source, rows of it at each star) for the full solve, each estimate and the DEM probes of `case`."""
    out = [("full solve", {s: group(rows, case, s) for s in stars})]
    for name in ESTIMATES:
        g = {s: [r for r in est if r["case"] == case and r["estimate"] == name and int(r["star_index"]) == s]
             for s in stars}
        if any(g.values()):
            out.append((name, g))
    g = {s: group(rows, probes, s) for s in stars}
    if any(g.values()):
        out.append(("DEM probes", g))
    return out


def plot_theory(rows, est, run, stars, gphi, path):
    """A1133 and A3311 against γ/Φ0, one series per estimate beside the full solve (and the DEM probes)."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), sharex=True)
    for col, (case, probes, title) in enumerate(THEORY_PANELS):
        title = title or f"μ = {run['friction']:g}, loading (`sliding_loading`)"
        for source, g in theory_series(rows, est, case, probes, stars, gphi):
            st = SOURCE_STYLE[source]
            x = [gphi[s] for s in stars if g[s]]
            for name, ls in (("A1133", "-"), ("A3311", "--")):
                y = [stats([r[name] for r in g[s]])[0] / 1e9 for s in stars if g[s]]
                axes[0, col].plot(x, y, ls=ls if source != "DEM probes" else "none", marker=st["marker"],
                                  color=st["color"], ms=6 if name == "A1133" else 5,
                                  mfc=st["color"] if name == "A1133" else "none",
                                  label=f"{source}: {name}")
            d = [stats([(r["A1133"] - r["A3311"]) / r["A1133"] for r in g[s]])[0] for s in stars if g[s]]
            axes[1, col].plot(x, d, ls="-" if source != "DEM probes" else "none", marker=st["marker"],
                              color=st["color"], ms=6, label=source)
        axes[0, col].set_title(f"{title}: A1133 (filled, solid), A3311 (open, dashed)", fontsize=10)
        axes[1, col].set_title(f"{title}: (A1133 − A3311)/A1133", fontsize=10)
        axes[0, col].set_ylabel("GPa")
        axes[1, col].axhline(0, color="k", lw=0.8)
    for ax in axes.flat:
        style_of_figures.gamma_axis(ax, gphi.values())
        ax.grid(alpha=0.3)
    for ax in axes[0]:
        ax.set_xlabel("")
    handles, labels = axes[1, 1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=9)
    fig.suptitle("The theory's estimates beside the full solve (means over the seeds)")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)


def theory_lines(rows, est, run, verdicts, stars, gphi, fig_dir):
    """The theory section: the verdicts per star point, the constants by source, the figure."""
    if not est:
        return ["Not computed in this run (no `estimates.csv`: a run from before the estimates, or `--estimates none`).",
                ""]
    plot_theory(rows, est, run, stars, gphi, os.path.join(fig_dir, "theory_a1133_a3311.png"))
    L = ["The study compares its DEM with a theory in which a pair of contacting particles deforms in force and "
         "moment balance while its other neighbours follow the mean strain. Beside every solve the pipeline "
         "computes that theory's estimates from the same network (docs/theory.md, a reconstruction): `affine` "
         "(nothing relaxes), `pair` (each contact's two particles relax, the network pair relaxation), "
         "`statistical` (the same with each particle's environment replaced by the mean over contacts of like "
         "orientation), `closed_form` (its isotropic, elastic closed form with the measured fabric: no "
         "A1133/A3311 split by construction). An estimate agrees qualitatively with the solve when it needs as many "
         "transversely isotropic constants (five or six) and, with six, gives A1133 − A3311 the same sign. Its "
         "major-symmetry defect is split into the part of its affine tangent alone (anisotropy of the organised "
         "slip) and the part of the relaxation (non-affine motion), and read against its floor, the same "
         "estimator's defect with every contact sticking.", ""]
    if verdicts is not None:
        for claim in verdicts.get("theory", []):
            if not claim["stars"]:
                continue
            L += [f"### `{claim['case']}`: theory against the solve" +
                  (" and the DEM probes" if any(len(x["sources"]) > 1 and x["sources"][1]["source"] == "probes"
                                               for x in claim["stars"]) else ""), ""]
            agree = claim["agreement"]
            L.append("Agreement (star points): " + ", ".join(
                f"{n} {agree[n]['n_agree']}/{agree[n]['n_stars']}" for n in ESTIMATES if n in agree) + ".")
            L += ["", "| star | γ/Φ0 | (A1133 − A3311)/A1133, constants, agreement, where the defect comes from |",
                  "| --- | --- | --- |"]
            for x in claim["stars"]:
                L.append(f"| {x['star']} | {x['gamma_over_phi0']:.3g} | {x['text']} |")
            L.append("")
    L += ["Constants by source (mean ± SD over the packings, GPa); error = ‖A_est − A‖/‖A‖ against the case's "
          "solve; seconds include the shared system build:", "",
          "| star | γ/Φ0 | case | source | A1111 | A3333 | A1133 | A3311 | A2323 | n const | defect | affine part | "
          "fluct. part | floor | error | seconds | inadmissible |", "| " + " | ".join(["---"] * 17) + " |"]
    cases = [c["name"] for c in run["cases"] if c.get("estimates")]
    for s in stars:
        for case in cases:
            for source, g in theory_series(rows, est, case, "", [s], gphi):
                g = g[s]
                if not g or source == "DEM probes":
                    continue
                cells = [gpa(*stats([r[c] for r in g])[:2]) for c in ("A1111", "A3333", "A1133", "A3311", "A2323")]
                m = lambda k: stats([r[k] for r in g])[0] if k in g[0] else float("nan")  # noqa: E731
                seconds = m("seconds") if source != "full solve" else m("wall_time")
                inadm = m("inadmissible_fraction")
                L.append(f"| {s} | {gphi[s]:.3g} | {case} | {source} | " + " | ".join(cells) +
                         f" | {int(round(m('ti_n_constants')))} | {sci(m('major_symmetry_defect'))} | "
                         f"{sci(m('affine_defect'))} | {sci(m('fluctuation_defect'))} | {sci(m('floor'))} | "
                         f"{sci(m('error'))} | {seconds:.3f} | {'–' if math.isnan(inadm) else f'{inadm:.3f}'} |")
    L += ["", "![theory beside the solve](figures/theory_a1133_a3311.png)", ""]
    return L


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
    style_of_figures.apply()
    out_dir = sys.argv[1]
    try:
        with open(os.path.join(out_dir, "pipeline.json")) as f:
            run = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{out_dir}/pipeline.json: {e}")
    rows = read_rows(os.path.join(out_dir, "results.csv"))
    if not rows:
        fail(f"{out_dir}/results.csv has no rows")
    est_path = os.path.join(out_dir, "estimates.csv")
    est = read_rows(est_path, text=("case", "estimate")) if os.path.exists(est_path) else None
    fig_dir = os.path.join(out_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    verdicts = None
    if os.path.exists(os.path.join(out_dir, "verdicts.json")):
        try:
            with open(os.path.join(out_dir, "verdicts.json")) as f:
                verdicts = json.load(f)
        except (OSError, ValueError) as e:
            fail(f"{out_dir}/verdicts.json: {e}")
    stars, gphi = star_list(rows)
    present = {r["case"] for r in rows}
    cases = [c["name"] for c in main_cases(run) if c["name"] in present]
    style = styles(run)
    plot_constants(rows, cases, stars, gphi, style, os.path.join(fig_dir, "constants.png"))
    plot_a1133_a3311(rows, run, stars, gphi, style, os.path.join(fig_dir, "a1133_a3311.png"))
    plot_defect(rows, cases, stars, gphi, style, os.path.join(fig_dir, "symmetry_defect.png"))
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
        txt = c.get("description", f"{c['contacts']} {c['direction']}, cap tolerance {c['cap_tolerance']:g}")
        L.append(f"- `{c['name']}`: {txt}")
    L.append("")
    L += ["## The reference study's claims, checked", ""]
    L += claim_sections(verdicts, run)
    L += ["## The theory beside the solve", ""]
    L += theory_lines(rows, est, run, verdicts, stars, gphi, fig_dir)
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
          "run's setup as root attribute `run`, the verdicts as root attribute `verdicts`.",
          "- `estimates.csv`: the theory's estimates, one row per seed × star point × case × estimate (columns in "
          "docs/cli.md \"pipeline\"); their tensors in `results.h5` under `/seed-<s>/star-<k>/<case>/estimates/<name>`.",
          "- `verdicts.json`: the claims above as the pipeline decided them (statistics, t-tests, verdicts).",
          "- `seed-<s>/`: the simulation of each packing (checkpoints star-<k>.h5, history.h5, scene.toml).",
          "- `figures/`: the PNG files above.", ""]
    with open(os.path.join(out_dir, "report.md.tmp"), "w") as f:
        f.write("\n".join(L))
    os.replace(os.path.join(out_dir, "report.md.tmp"), os.path.join(out_dir, "report.md"))


if __name__ == "__main__":
    main()
