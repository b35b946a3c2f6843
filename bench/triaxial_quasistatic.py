#!/usr/bin/python3
"""Is the triaxial path quasi-static? The same scene run three ways — as given, straining 10x
slower (strain_per_step / 10), and relaxing 10x harder at the star points
(star_unbalanced_force_ratio / 10) — and the star points compared: q, q_N, k, Phi and p, with the
largest relative difference of q from the run as given, and each run's wall time.

    bench/triaxial_quasistatic.py [--scene data/scenes/quick.toml] [--granstiff build/bin/granstiff]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

import h5py


def variant(text, key, factor):
    m = re.search(rf"^{key}\s*=\s*([0-9.eE+-]+)", text, flags=re.M)
    if not m:
        sys.exit(f"the scene has no triaxial key {key}")
    return text[:m.start(1)] + repr(float(m.group(1)) * factor) + text[m.end(1):]


def run(granstiff, text, out):
    scene = out + ".toml"
    with open(scene, "w") as f:
        f.write(text)
    t0 = time.monotonic()
    subprocess.run([granstiff, "simulate", scene, "--out", out], check=True, stdout=subprocess.DEVNULL)
    seconds = time.monotonic() - t0
    stars = []
    k = 0
    while os.path.exists(os.path.join(out, f"star-{k}.h5")):
        with h5py.File(os.path.join(out, f"star-{k}.h5"), "r") as f:
            o = f["observables"]
            stars.append({name: float(o[name]["value"][()]) for name in
                          ("q", "q_normal", "coordination", "volume_strain", "pressure")} |
                         {"g": float(o["star_point/gamma_over_phi0/value"][()])})
        k += 1
    return seconds, stars


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default="data/scenes/quick.toml")
    ap.add_argument("--granstiff", default="build/bin/granstiff")
    args = ap.parse_args()
    text = open(args.scene).read()
    runs = {
        "as given": text,
        "strain 10x slower": variant(text, "strain_per_step", 0.1),
        "relax 10x harder": variant(text, "star_unbalanced_force_ratio", 0.1),
    }
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, t) in enumerate(runs.items()):
            results[name] = run(args.granstiff, t, os.path.join(tmp, f"run{i}"))
    base = results["as given"][1]
    print(f"scene {args.scene}")
    print("| run | wall s | " + " | ".join(f"q @ {s['g']:.2f}" for s in base) + " | max rel. diff of q (γ/Φ0 ≤ 0.5) | max rel. diff of q (all) |")
    print("|---|---|" + "---|" * len(base) + "---|---|")
    for name, (seconds, stars) in results.items():
        diffs = [abs(s["q"] - b["q"]) / abs(b["q"]) for s, b in zip(stars, base) if b["g"] > 0]
        small = [d for d, b in zip(diffs, [b for b in base if b["g"] > 0]) if b["g"] <= 0.5]
        print(f"| {name} | {seconds:.1f} | " + " | ".join(f"{s['q'] / 1e3:.1f}" for s in stars) +
              f" | {max(small):.1e} | {max(diffs):.1e} |")
    print()
    print("| run | " + " | ".join(f"k @ {s['g']:.2f}" for s in base) + " | " + " | ".join(f"Φ @ {s['g']:.2f}" for s in base[-1:]) + " |")
    print("|---|" + "---|" * (len(base) + 1))
    for name, (seconds, stars) in results.items():
        print(f"| {name} | " + " | ".join(f"{s['coordination']:.3f}" for s in stars) + f" | {stars[-1]['volume_strain']:.2e} |")


if __name__ == "__main__":
    main()
