#!/usr/bin/python3
"""YADE's packings come in: a periodic Hertz-Mindlin packing made by YADE, written by granstiff's
exporter (apps/python/yade_export.py) and imported, keeps YADE's contacts, stress and torques.
Usage: check_yade_peer.py GRANSTIFF EXPORTER PACKING_SCRIPT SCRATCH (exit 77 without yade)"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

granstiff, exporter, packing_script, scratch = (os.path.abspath(a) for a in sys.argv[1:5])
yade = shutil.which("yade")
if not yade:
    print("YADE is not installed (GRANSTIFF_PEERS=1 scripts/setup)")
    sys.exit(77)
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
arrays = os.path.join(scratch, "yade.h5")
p = subprocess.run([yade, "-n", "-x", packing_script, exporter, arrays], capture_output=True, text=True, cwd=scratch)
if p.returncode != 0 or not os.path.exists(arrays):
    sys.exit(f"YADE failed ({p.returncode}): {p.stdout[-1500:]} {p.stderr[-1500:]}")
ck = os.path.join(scratch, "yade-ck.h5")
p = subprocess.run([granstiff, "import", "arrays", arrays, "--material", arrays + ".material.toml", "--friction", "0.4",
                    "--out", ck], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"import failed: {p.stderr}")
yade_side = np.load(arrays + ".yade.npz")
with h5py.File(arrays, "r") as f:
    n_interactions = len(f["contacts/pairs"])
if f"{n_interactions} contacts given a tangential force" not in p.stdout:
    sys.exit(f"not every YADE interaction got its shear force: {p.stdout}")
inspect = json.loads(subprocess.run([granstiff, "inspect", ck, "--json"], capture_output=True, text=True).stdout)
# YADE's getStress is sum f (x) l / V as it is: its antisymmetric part is the particles' unbalanced
# torques; granstiff reports the symmetric part.
stress_ours, stress_yade = np.array(inspect["stress"]), 0.5 * (yade_side["stress"] + yade_side["stress"].T)
err_stress = np.abs(stress_ours - stress_yade).max() / np.abs(stress_yade).max()
with h5py.File(ck, "r") as f:
    torque = f["/parameters/restart/particles/torque"][()]
scale = np.abs(yade_side["torque"]).max()
err_t = np.abs(torque - yade_side["torque"]).max() / scale
flipped = np.abs(torque + yade_side["torque"]).max() / scale
print(f"{n_interactions} interactions; stress vs YADE's {err_stress:.1e}; torques {err_t:.1e} (flipped {flipped:.1e})")
if not err_stress < 1e-6:
    sys.exit("the imported state's stress is not YADE's")
if not (err_t < 1e-2 < flipped):
    sys.exit("the imported shear forces do not give YADE's torques")
solve = json.loads(subprocess.run([granstiff, "solve", ck, "--json", "--contacts", "sliding"], capture_output=True,
                                  text=True).stdout)
if not solve["defined"]:
    sys.exit("the static solve of the YADE packing is not defined")
print("YADE packing imported: contacts, stress and torques as YADE's")
