#!/usr/bin/python3
"""LAMMPS as the distributed DEM: a granstiff checkpoint exported to LAMMPS, run there on 2 MPI ranks at
fixed cell, and imported back, gives the A of the checkpoint itself (to the documented difference), and
LAMMPS's own torques agree with the ones granstiff computes from the imported tangential forces (which
checks the sign and the atom each force acts on).
Usage: check_lammps_peer.py GRANSTIFF CHECKPOINT SCENE.toml SCRATCH (exit 77 without lmp or mpirun)"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

granstiff, checkpoint, scene, scratch = sys.argv[1:5]
lmp, mpirun = shutil.which("lmp"), shutil.which("mpirun")
if not lmp or not mpirun:
    print("LAMMPS or mpirun is not installed (GRANSTIFF_PEERS=1 scripts/setup)")
    sys.exit(77)
shutil.rmtree(scratch, ignore_errors=True)


def run(args, cwd=None):
    p = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}): {p.stdout[-2000:]} {p.stderr[-2000:]}")
    return p.stdout


def solve(ck, *options):
    j = json.loads(run([granstiff, "solve", ck, "--json", *options]))
    return np.array(j["A_mandel"])


with h5py.File(checkpoint, "r") as f:
    mu = float(f["/parameters/restart/friction"][()])
run([granstiff, "export", "lammps", checkpoint, "--out", scratch])
ranks = ["-n", "2", "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
log = run([mpirun, *ranks, lmp, "-in", "in.granstiff", "-var", "steps", "300", "-log", "none"], cwd=scratch)
if "on 2 procs" not in log:
    sys.exit(f"LAMMPS did not run on 2 ranks: {log[-1000:]}")
imported = os.path.join(scratch, "imported.h5")
run([granstiff, "import", "lammps", os.path.join(scratch, "atoms.dump"), "--contacts",
     os.path.join(scratch, "contacts.dump"), "--out", imported, "--material", scene, "--friction", str(mu)])

# The documented difference: LAMMPS starts every contact at f_T = 0 (it cannot be given the history)
# and relaxes 300 steps at fixed cell; the lever arms differ by delta/2 (LAMMPS: R, granstiff: R - delta/2).
for case in (["--contacts", "frozen", "--geometric", "off"], ["--contacts", "frozen"], ["--contacts", "sliding"]):
    a, b = solve(imported, *case), solve(checkpoint, *case)
    err = np.linalg.norm(a - b) / np.linalg.norm(b)
    print(f"solve {' '.join(case)}: LAMMPS round trip differs by {err:.1e}")
    if not err < 1e-3:
        sys.exit(f"solve {' '.join(case)}: {err:.3e} >= 1e-3")

# LAMMPS's torque on each atom against granstiff's from the imported f_T (on `second`, lever R - delta/2).
frame = open(os.path.join(scratch, "atoms.dump")).read().split("ITEM: ATOMS")[-1].splitlines()
cols = frame[0].split()
rows = np.array([[float(v) for v in line.split()] for line in frame[1:] if line.strip()])
tq_lammps = rows[:, [cols.index(c) for c in ("tqx", "tqy", "tqz")]]
with h5py.File(imported, "r") as f:
    tq_ours = f["/parameters/restart/particles/torque"][()]
    order = np.argsort(f["/parameters/restart/particles/id"][()])
scale = np.abs(tq_lammps).max()
diff = np.abs(tq_ours[order] - tq_lammps).max() / scale
flipped = np.abs(tq_ours[order] + tq_lammps).max() / scale
print(f"torques: granstiff vs LAMMPS {diff:.1e} of the largest (with the sign flipped: {flipped:.1e})")
if not (scale > 0 and diff < 1e-2 < flipped):
    sys.exit("the imported tangential forces do not give LAMMPS's torques")
print("LAMMPS on 2 ranks and back: A and torques as granstiff's")
