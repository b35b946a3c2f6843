#!/usr/bin/python3
"""granstiff export h5md: Debian's MDAnalysis opens the file and reads the checkpoint's positions, box
and time (in its own units: Angstrom, ps). Usage: check_export_h5md.py GRANSTIFF CHECKPOINT OUT (77 without it)"""
import subprocess
import sys
import warnings

import h5py
import numpy as np

try:
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
except ImportError:
    print("MDAnalysis is not installed (python3-mdanalysis: scripts/setup)")
    sys.exit(77)

granstiff, checkpoint, out = sys.argv[1:4]
p = subprocess.run([granstiff, "export", "h5md", checkpoint, "--out", out, "--force"], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"export failed: {p.stderr}")
with h5py.File(checkpoint, "r") as f:
    x = f["/particles/grains/position/value"][0]
    H = f["/parameters/restart/cell"][()]
    t = f["/particles/grains/position/time"][0]
u = mda.Universe.empty(len(x), trajectory=False)
u.load_new(out, format="H5MD")
angstrom, ps = 1e-10, 1e-12
errors = []
if u.trajectory.n_frames != 1:
    errors.append(f"{u.trajectory.n_frames} frames")
if not np.allclose(u.atoms.positions * angstrom, x, rtol=1e-6, atol=0):
    errors.append("positions differ from the checkpoint's")
if not np.allclose(u.dimensions[:3] * angstrom, np.linalg.norm(H, axis=0), rtol=1e-6) or not np.allclose(u.dimensions[3:], 90):
    errors.append(f"box {u.dimensions} is not the cell {H}")
if not np.isclose(u.trajectory.ts.time * ps, t, rtol=1e-9):
    errors.append(f"time {u.trajectory.ts.time} ps is not {t} s")
if errors:
    sys.exit("\n".join(errors))
print(f"MDAnalysis {mda.__version__} reads {len(x)} positions, the box and the time")
