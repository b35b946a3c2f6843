#!/usr/bin/python3
"""LIGGGHTS's packings come in: a granstiff checkpoint exported (packing.data), stirred with random
velocities and run 200 steps in LIGGGHTS with its Hertz model and tangential history, then imported
from its dumps (`import liggghts ... --contacts`): every contact keeps its tangential force, and the
torques granstiff computes from them equal LIGGGHTS's own (the sign, the atom and the lever arm).
Usage: check_liggghts_peer.py GRANSTIFF CHECKPOINT SCENE.toml SCRATCH (exit 77 without liggghts)"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

granstiff, checkpoint, scene, scratch = sys.argv[1:5]
liggghts = shutil.which("liggghts")
if not liggghts:
    print("LIGGGHTS is not installed (GRANSTIFF_PEERS=1 scripts/setup)")
    sys.exit(77)
shutil.rmtree(scratch, ignore_errors=True)


def run(args, cwd=None):
    p = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({p.returncode}): {p.stdout[-2000:]} {p.stderr[-2000:]}")
    return p.stdout


run([granstiff, "export", "lammps", checkpoint, "--out", scratch])
data = os.path.join(scratch, "packing.data")
head, velocities = open(data).read().split("\nVelocities\n")
rng = np.random.default_rng(1)
rows = []
for line in velocities.strip().splitlines():
    v, w = rng.normal(0, 1e-3, 3), rng.normal(0, 10, 3)
    rows.append(f"{line.split()[0]} {v[0]!r} {v[1]!r} {v[2]!r} {w[0]!r} {w[1]!r} {w[2]!r}")
open(data, "w").write(head + "\nVelocities\n\n" + "\n".join(rows) + "\n")
with h5py.File(checkpoint, "r") as f:
    G = f["/parameters/material"].attrs["shear_modulus"]
    nu = f["/parameters/material"].attrs["poisson"]
    dt = float(f["/parameters/restart/time_step"][()])
deck = f"""atom_style sphere
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
hard_particles yes
read_data packing.data
neighbor 2e-5 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {2 * G * (1 + nu)!r}
fix m2 all property/global poissonsRatio peratomtype {nu!r}
fix m3 all property/global coefficientRestitution peratomtypepair 1 1.0
fix m4 all property/global coefficientFriction peratomtypepair 1 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep {dt!r}
fix integrate all nve/sphere
compute pg all pair/gran/local id force_tangential
dump dc all local 200 contacts.dump c_pg[1] c_pg[2] c_pg[3] c_pg[4] c_pg[5] c_pg[6]
dump_modify dc format "%.17g %.17g %.17g %.17g %.17g %.17g"
dump da all custom 200 atoms.dump id x y z radius tqx tqy tqz
dump_modify da format "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g" sort id
run 200
"""
open(os.path.join(scratch, "in.liggghts"), "w").write(deck)
run([liggghts, "-in", "in.liggghts", "-log", "none"], cwd=scratch)
ck = os.path.join(scratch, "imported.h5")
out = run([granstiff, "import", "liggghts", os.path.join(scratch, "atoms.dump"), "--contacts",
           os.path.join(scratch, "contacts.dump"), "--out", ck, "--material", scene, "--friction", "0.4"])
n_listed = int(open(os.path.join(scratch, "contacts.dump")).read().split("ITEM: NUMBER OF ENTRIES")[-1].split()[0])
if f"{n_listed} contacts given a tangential force" not in out:
    sys.exit(f"not every LIGGGHTS contact kept its tangential force ({n_listed} listed): {out}")
frame = open(os.path.join(scratch, "atoms.dump")).read().split("ITEM: ATOMS")[-1].splitlines()
cols = frame[0].split()
table = np.array([[float(v) for v in line.split()] for line in frame[1:] if line.strip()])
tq = table[:, [cols.index(c) for c in ("tqx", "tqy", "tqz")]]
with h5py.File(ck, "r") as f:
    r = f["/parameters/restart"]
    ours = r["particles/torque"][()]
    order = np.argsort(r["particles/id"][()])
    capped = r["history/sliding"][()] == 1
    # A contact granstiff capped at mu f_N (LIGGGHTS caps with the normal force of the step before, so a
    # contact that is opening can carry more there): its two particles are left out of the comparison.
    exclude = np.zeros(len(ours), bool)
    exclude[r["pairs/first"][()][capped]] = exclude[r["pairs/second"][()][capped]] = True
keep = ~exclude[order]
scale = np.abs(tq).max()
diff = np.abs(ours[order][keep] - tq[keep]).max() / scale
flipped = np.abs(ours[order][keep] + tq[keep]).max() / scale
print(f"{n_listed} contacts ({capped.sum()} capped here); torques of the other {keep.sum()} particles vs "
      f"LIGGGHTS {diff:.1e} of the largest (flipped {flipped:.1e})")
if keep.sum() < 0.8 * len(keep):
    sys.exit("too many contacts capped for the comparison to mean anything")
if not (scale > 0 and diff < 1e-4 < flipped):  # 8e-6 measured: LIGGGHTS's dumped forces give its torques to that
    sys.exit("the imported tangential forces do not give LIGGGHTS's torques")
print("LIGGGHTS dumps imported: tangential forces and torques as LIGGGHTS's")
