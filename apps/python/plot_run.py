#!/usr/bin/python3
"""Figures of a triaxial run directory (called by `granstiff plot RUN_DIR`).

Reads RUN_DIR/history.h5 and RUN_DIR/star-*.h5 and writes, as PNG files in the output folder:
  path_q.png     q, q_N, q_T against gamma/Phi0, star points marked
  path_k.png     coordination k (with and without rattlers) against gamma/Phi0
  path_p.png     mean pressure against gamma/Phi0 (does the servo hold it?), with the +-1% band
  path_quasistatic.png  inertial number and kinetic/elastic energy ratio along the path
Only the rows of the triaxial stage are drawn: those from the first star point on.
"""
import argparse
import glob
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(msg):
    print(f"granstiff plot: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read_history(path):
    try:
        with h5py.File(path, "r") as f:
            o = f["observables"]
            rows = {name: o[name]["value"][()] for name in o if "value" in o[name]}
            rows["step"] = o["pressure"]["step"][()]
            return rows
    except (OSError, KeyError) as e:
        fail(f"history {path}: {e}")


def read_star_points(run_dir):
    stars = []
    for path in glob.glob(os.path.join(run_dir, "star-*.h5")):
        try:
            with h5py.File(path, "r") as f:
                sp = f["observables/star_point"]
                stars.append({
                    "index": int(sp["index/value"][()]),
                    "gamma_over_phi0": float(sp["gamma_over_phi0/value"][()]),
                    "phi0": float(sp["phi0/value"][()]),
                    "q": float(sp["q/value"][()]),
                    "pressure": float(sp["pressure/value"][()]),
                    "step": int(f["observables/stress/step"][()]),
                    "k": float(f["observables/coordination/value"][()]),
                    "k_nr": float(f["observables/coordination_no_rattlers/value"][()]),
                })
        except (OSError, KeyError) as e:
            fail(f"checkpoint {path}: {e}")
    return sorted(stars, key=lambda s: s["index"])


def mark_stars(ax, stars, key, scale=1.0):
    if stars:
        ax.plot([s["gamma_over_phi0"] for s in stars], [s[key] * scale for s in stars], "k*", ms=11,
                label="star points", zorder=5)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", help="folder for the PNG files (default: RUN_DIR)")
    ap.add_argument("--phi0", type=float, help="Phi0 when the run has no star point yet")
    args = ap.parse_args()
    out = args.out or args.run_dir
    os.makedirs(out, exist_ok=True)
    h = read_history(os.path.join(args.run_dir, "history.h5"))
    stars = read_star_points(args.run_dir)
    if not stars and not args.phi0:
        fail(f"{args.run_dir}: no star-*.h5 checkpoint (no triaxial stage yet?); give --phi0 to plot anyway")
    phi0 = stars[0]["phi0"] if stars else args.phi0
    # From the star-0 row on (the last row at its step: the compression's final row shares the
    # step but still measures strains from the gas).
    first = stars[0]["step"] if stars else 0
    at_first = np.nonzero(h["step"] == first)[0]
    m = np.arange(len(h["step"])) >= (at_first[-1] if len(at_first) else 0)
    g = h["shear_strain"][m] / phi0
    p_target = stars[0]["pressure"] if stars else np.median(h["pressure"][m])
    written = []

    def save(fig, ax, name, ylabel, xlabel=r"$\gamma/\Phi_0$", which="major"):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3, which=which)
        ax.legend()
        path = os.path.join(out, name)
        fig.tight_layout()
        fig.savefig(path + ".tmp.png", dpi=120)
        os.replace(path + ".tmp.png", path)  # never a half-written figure
        plt.close(fig)
        written.append(path)

    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(g, h["q"][m] / 1e3, "-", label="q")
    ax.plot(g, h["q_normal"][m] / 1e3, "--", label="q$_N$ (normal forces)")
    ax.plot(g, h["q_tangential"][m] / 1e3, ":", label="q$_T$ (tangential forces)")
    mark_stars(ax, stars, "q", 1e-3)
    ax.set_title("Triaxial test at constant pressure")
    save(fig, ax, "path_q.png", "deviatoric stress q = $-(\\sigma_{33}-\\sigma_{11})/2$  [kPa]",
         xlabel=r"$\gamma/\Phi_0$   ($\gamma = -(\varepsilon_{33}-\varepsilon_{11})/2$, $\Phi_0$ = %.3g)" % phi0)

    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(g, h["coordination"][m], "-", label="k (all particles)")
    ax.plot(g, h["coordination_no_rattlers"][m], "--", label="k (rattlers excluded)")
    mark_stars(ax, stars, "k")
    save(fig, ax, "path_k.png", "coordination number k  [contacts per particle]")

    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(g, h["pressure"][m] / 1e3, "-", label="p")
    ax.axhspan(0.99 * p_target / 1e3, 1.01 * p_target / 1e3, color="g", alpha=0.12, label="target ±1%")
    mark_stars(ax, stars, "pressure", 1e-3)
    save(fig, ax, "path_p.png", "mean pressure p = $-$tr$\\sigma$/3  [kPa]")

    fig, ax = plt.subplots(figsize=(6, 4.2))
    shearing = h["inertial_number"][m] > 0
    ax.semilogy(g[shearing], h["inertial_number"][m][shearing], ".", ms=3, label="inertial number I")
    ee = np.maximum(h["elastic_energy"][m], 1e-300)
    ax.semilogy(g, h["kinetic_energy"][m] / ee, ".", ms=3, label="kinetic / elastic energy")
    ax.set_title("Is the path quasi-static?")
    save(fig, ax, "path_quasistatic.png", "[1]", which="both")

    for path in written:
        print(path)


if __name__ == "__main__":
    main()
