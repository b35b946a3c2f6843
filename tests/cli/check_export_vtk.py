#!/usr/bin/python3
"""granstiff export vtk: VTK's own reader (vtkHDFReader) opens the three files, with the checkpoint's
counts and values. Usage: check_export_vtk.py GRANSTIFF CHECKPOINT SCRATCH_DIR (exit 77 without VTK)"""
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

try:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOHDF import vtkHDFReader
except ImportError:
    print("VTK's Python module is not installed (python3-vtk9: scripts/setup)")
    sys.exit(77)

granstiff, checkpoint, out = sys.argv[1:4]
shutil.rmtree(out, ignore_errors=True)
p = subprocess.run([granstiff, "export", "vtk", checkpoint, "--out", out], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"export failed: {p.stderr}")


def read(name):
    r = vtkHDFReader()
    r.SetFileName(os.path.join(out, name))
    r.Update()
    return r.GetOutput()


with h5py.File(checkpoint, "r") as f:
    radius = f["/particles/grains/radius"][()]
    normal_force = f["/contacts/normal_force"][()]
    branch = f["/contacts/branch"][()]
    H = f["/parameters/restart/cell"][()]

grains, contacts, cell = read("grains.vtkhdf"), read("contacts.vtkhdf"), read("cell.vtkhdf")
errors = []
if grains.GetNumberOfPoints() != len(radius) or grains.GetNumberOfCells() != len(radius):
    errors.append(f"grains: {grains.GetNumberOfPoints()} points, {grains.GetNumberOfCells()} cells, expected {len(radius)}")
if not np.array_equal(vtk_to_numpy(grains.GetPointData().GetArray("radius")), radius):
    errors.append("grains: the radius field is not the checkpoint's")
if contacts.GetNumberOfCells() != len(normal_force) or contacts.GetNumberOfPoints() != 2 * len(normal_force):
    errors.append(f"contacts: {contacts.GetNumberOfCells()} lines, expected {len(normal_force)}")
if not np.array_equal(vtk_to_numpy(contacts.GetCellData().GetArray("normal_force")), normal_force):
    errors.append("contacts: the normal_force field is not the checkpoint's")
pts = vtk_to_numpy(contacts.GetPoints().GetData())
lengths = np.linalg.norm(pts[1::2] - pts[0::2], axis=1)
if not np.allclose(lengths, np.linalg.norm(branch, axis=1), rtol=1e-12, atol=0):
    errors.append("contacts: the lines are not the branch vectors (a periodic contact drawn across the cell?)")
corners = vtk_to_numpy(cell.GetPoints().GetData())
if cell.GetNumberOfCells() != 1 or not np.allclose(corners[6], H.sum(axis=1), rtol=1e-14):
    errors.append("cell: not the periodic cell's hexahedron")
again = subprocess.run([granstiff, "export", "vtk", checkpoint, "--out", out], capture_output=True, text=True)
if again.returncode != 1 or "exists (pass --force" not in again.stderr:
    errors.append(f"a second export overwrote the files without --force: {again.stderr}")
if errors:
    sys.exit("\n".join(errors))
print(f"VTK reads {len(radius)} spheres, {len(normal_force)} contacts and the cell")
