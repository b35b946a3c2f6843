#!/usr/bin/python3
"""granstiff import: a checkpoint's own packing, written as an arrays file, a LAMMPS data file and a
(triclinic) LAMMPS dump, comes back as a checkpoint whose solve gives the original's A; bad input is
refused with a reason and writes nothing.
Usage: check_import.py GRANSTIFF CHECKPOINT SCENE.toml SCRATCH_DIR"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

granstiff, source, scene, scratch = sys.argv[1:5]
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)


def run(*args, ok=True):
    p = subprocess.run([granstiff, *args], capture_output=True, text=True)
    if ok and p.returncode != 0:
        sys.exit(f"granstiff {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    if not ok and p.returncode != 1:
        sys.exit(f"granstiff {' '.join(args)}: status {p.returncode}, expected 1: {p.stdout}{p.stderr}")
    return p


def solve(ck, *options):
    j = json.loads(run("solve", ck, "--json", *options).stdout)
    if not j["defined"] or j["n_rattlers"] > 0.2 * j["n_particles"]:
        sys.exit(f"solve {ck}: A not defined or mostly rattlers ({j['n_rattlers']} of {j['n_particles']})")
    return np.array(j["A_mandel"])


def close(a, b, tol, what):
    err = np.linalg.norm(a - b) / np.linalg.norm(b)
    if not err <= tol:
        sys.exit(f"{what}: relative difference {err:.3e} > {tol}")
    print(f"{what}: relative difference {err:.1e}")


with h5py.File(source, "r") as f:
    r = f["/parameters/restart"]
    H = r["cell"][()]
    s = r["particles/position"][()]
    radius = r["particles/radius"][()]
    first, second = r["pairs/first"][()], r["pairs/second"][()]
    shift = r["pairs/shift"][()]
    overlap = r["pair_forces/overlap"][()]
    f_t = r["history/tangential_force"][()]
    mu = float(r["friction"][()])
x = s @ H.T  # Cartesian positions, x = H s
touch = overlap > 0
assert mu > 0 and touch.sum() > 100, "the source checkpoint should be a frictional packing"

# 1. arrays, with int64 indices and the contacts' tangential forces: A of every case as the original's.
arrays = os.path.join(scratch, "packing.h5")
with h5py.File(arrays, "w") as f:
    f["positions"] = x
    f["radii"] = radius
    f["cell"] = H.T  # rows: the cell vectors
    f["contacts/pairs"] = np.stack([first[touch], second[touch]], axis=1).astype(np.int64)
    f["contacts/shifts"] = shift[touch].astype(np.int64)
    f["contacts/tangential_forces"] = f_t[touch]
imported = os.path.join(scratch, "imported.h5")
out = run("import", "arrays", arrays, "--out", imported, "--material", scene, "--friction", str(mu)).stdout
if f"{touch.sum()} contacts given a tangential force" not in out:
    sys.exit(f"the import did not attach every contact's history: {out}")
for case in (["--contacts", "frozen"], ["--contacts", "sliding"], ["--contacts", "frozen", "--geometric", "off"]):
    close(solve(imported, *case), solve(source, *case), 1e-9, f"arrays import, solve {' '.join(case)}")
a = json.loads(run("inspect", imported, "--json").stdout)
b = json.loads(run("inspect", source, "--json").stdout)
if a["n_contacts"] != b["n_contacts"] or abs(a["pressure"] - b["pressure"]) > 1e-9 * b["pressure"]:
    sys.exit(f"inspect: {a['n_contacts']} contacts, p = {a['pressure']} against {b['n_contacts']}, {b['pressure']}")
probe = json.loads(run("probe", imported, "--json", "--tolerance", "1e-5", "--strain", "1e-6", "--threads", "1").stdout)
close(np.array(probe["A_mandel"]), solve(source, "--contacts", "sliding"), 0.2, "probe of the imported state vs solve")

# 2. a LAMMPS data file (atom_style sphere, no history): with the prestress terms off, K has no
# tangential force in it, so frozen A equals the original's.
data = os.path.join(scratch, "packing.data")
with open(data, "w") as f:
    f.write(f"LAMMPS data file written by check_import.py\n\n{len(radius)} atoms\n1 atom types\n\n")
    f.write(f"0 {H[0,0]!r} xlo xhi\n0 {H[1,1]!r} ylo yhi\n0 {H[2,2]!r} zlo zhi\n\nAtoms # sphere\n\n")
    for k, (p, rk) in enumerate(zip(x, radius)):
        f.write(f"{k + 1} 1 {2 * rk!r} 2500 {p[0]!r} {p[1]!r} {p[2]!r} 0 0 0\n")
from_data = os.path.join(scratch, "from_data.h5")
run("import", "lammps", data, "--out", from_data, "--material", scene)
close(solve(from_data, "--geometric", "off"), solve(source, "--geometric", "off"), 1e-9, "LAMMPS data import, frozen, prestress off")

# 3. the same packing sheared into a tilted cell: a triclinic dump (scaled coordinates and
# diameters) and an arrays file of it give the same checkpoint.
F = np.eye(3)
F[0, 1], F[0, 2], F[1, 2] = 2e-4, -1.5e-4, 1e-4
Ht, xt = F @ H, x @ F.T
tilted = os.path.join(scratch, "tilted.h5")
with h5py.File(tilted, "w") as f:
    f["positions"], f["radii"], f["cell"] = xt, radius.astype(np.float64), Ht.T
xy, xz, yz = Ht[0, 1], Ht[0, 2], Ht[1, 2]
lo = np.array([-0.7, 0.1, 2.0])  # the box's origin need not be 0
dump = os.path.join(scratch, "tilted.dump")
with open(dump, "w") as f:
    f.write("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z radius\n1 0 0 0 0.1\n2 0.5 0.5 0.5 0.1\n")
    f.write(f"ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n{len(radius)}\nITEM: BOX BOUNDS xy xz yz pp pp pp\n")
    f.write(f"{lo[0] + min(0, xy, xz, xy + xz)!r} {lo[0] + Ht[0,0] + max(0, xy, xz, xy + xz)!r} {xy!r}\n")
    f.write(f"{lo[1] + min(0, yz)!r} {lo[1] + Ht[1,1] + max(0, yz)!r} {xz!r}\n{lo[2]!r} {lo[2] + Ht[2,2]!r} {yz!r}\n")
    f.write("ITEM: ATOMS id type xs ys zs diameter\n")
    for k in np.random.default_rng(1).permutation(len(radius)):  # any order
        f.write(f"{k + 1} 1 {s[k,0]!r} {s[k,1]!r} {s[k,2]!r} {2 * radius[k]!r}\n")
for name, fmt, path in (("t1.h5", "arrays", tilted), ("t2.h5", "lammps", dump)):
    run("import", fmt, path, "--out", os.path.join(scratch, name), "--material", scene, "--friction", str(mu))
a_tilted = solve(os.path.join(scratch, "t1.h5"), "--geometric", "off")
a_dump = solve(os.path.join(scratch, "t2.h5"), "--geometric", "off")
close(a_dump, a_tilted, 1e-9, "triclinic dump (last frame) vs arrays of the tilted cell")
if np.linalg.norm(a_tilted - solve(from_data, "--geometric", "off")) < 1e-4 * np.linalg.norm(a_tilted):
    sys.exit("the tilted cell's A equals the untilted one's: the tilt was lost")

# 4. bad input: a reason naming the file and the value, nothing written, nothing overwritten.
def refused(path_in, fmt, pattern, *extra):
    target = os.path.join(scratch, "refused.h5")
    p = run("import", fmt, path_in, "--out", target, "--material", scene, *extra, ok=False)
    if pattern not in p.stderr or os.path.exists(target) or len(p.stderr.strip().splitlines()) != 1:
        sys.exit(f"import of {path_in}: expected one line with {pattern!r} and no file, got {p.stderr!r}")
    if any(".granstiff-tmp" in n for n in os.listdir(scratch)):
        sys.exit("a temporary file was left behind")

def variant(name, edit):
    path = os.path.join(scratch, name)
    shutil.copy(arrays, path)
    with h5py.File(path, "a") as f:
        edit(f)
    return path

def too_large(f):
    d = 1.2 * f["radii"][()]
    del f["radii"]
    f["radii"] = d

def wrong_shift(f):
    sh = f["contacts/shifts"][()]
    k = int(np.argmax(np.abs(sh).sum(axis=1) > 0)) if (np.abs(sh).sum(axis=1) > 0).any() else 0
    sh[k] += np.array([1, 0, 0])
    del f["contacts/shifts"]
    f["contacts/shifts"] = sh

def outside(f):
    pairs = f["contacts/pairs"][()]
    pairs[3, 1] = len(radius) + 5
    del f["contacts/pairs"]
    f["contacts/pairs"] = pairs

def twice(f):
    for name in ("pairs", "shifts", "tangential_forces"):
        a = f["contacts/" + name][()]
        del f["contacts/" + name]
        f["contacts/" + name] = np.concatenate([a, a[:1]])

refused(variant("too_large.h5", too_large), "arrays", "of the smaller radius")
refused(variant("twice.h5", twice), "arrays", "listed before, as contact 0")
refused(variant("shift.h5", wrong_shift), "arrays", "contact")
refused(variant("outside.h5", outside), "arrays", "outside 0 .. ")
refused(variant("nocell.h5", lambda f: f.__delitem__("cell")), "arrays", "no dataset /cell")
refused(variant("noshifts.h5", lambda f: f.__delitem__("contacts/shifts")), "arrays", "/contacts has no shifts")
refused(data, "arrays", "packing.data")
refused(arrays, "lammps", "packing.h5")
mtime = os.stat(imported).st_mtime_ns
p = run("import", "arrays", arrays, "--out", imported, "--material", scene, ok=False)
if "exists (pass --force" not in p.stderr or os.stat(imported).st_mtime_ns != mtime:
    sys.exit(f"an existing --out was not kept: {p.stderr}")
p = run("import", "arrays", arrays, "--out", os.path.join(scratch, "x.h5"), ok=False)
if "--material FILE.toml or as all of" not in p.stderr:
    sys.exit(f"a missing material was not refused clearly: {p.stderr}")
print("import: arrays, LAMMPS data and triclinic dump round trips; bad input refused")
