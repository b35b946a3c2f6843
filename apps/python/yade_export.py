"""Writes a YADE scene's periodic sphere packing in granstiff's `arrays` import format (docs/import.md).

Run inside YADE (installed next to the granstiff binary as granstiff_yade_export.py):
    yade -n -x granstiff_yade_export.py SCENE.yade[.gz] OUT.h5      # a saved scene
or, in a YADE script after the simulation:
    exec(open("granstiff_yade_export.py").read()); write_granstiff_arrays("OUT.h5")
It writes OUT.h5 (positions, radii, cell, velocities, spins, ids, and every real sphere-sphere
interaction with its cellDist shift, shear force on id2 and sliding flag) and OUT.material.toml
(shear modulus, Poisson's ratio and density of the spheres' FrictMat; friction = tan(frictionAngle)),
then: granstiff import arrays OUT.h5 --material OUT.material.toml --friction MU --out CK.h5
"""
import math
import os
import sys

import h5py
import numpy as np


def write_granstiff_arrays(path):
    from yade import O
    from yade.wrapper import Sphere

    if not O.periodic:
        raise SystemExit(f"{path}: the scene is not periodic (O.periodic is False): granstiff needs a periodic cell")
    spheres = [b for b in O.bodies if b is not None and isinstance(b.shape, Sphere)]
    if len(spheres) < 2:
        raise SystemExit(f"{path}: the scene has {len(spheres)} spheres")
    row = {b.id: k for k, b in enumerate(spheres)}
    pairs, shifts, shear, sliding = [], [], [], []
    for i in O.interactions:
        if not i.isReal or i.id1 not in row or i.id2 not in row:
            continue
        fn, fs = i.phys.normalForce, i.phys.shearForce
        pairs.append((row[i.id1], row[i.id2]))
        shifts.append(tuple(i.cellDist))          # id2 is shifted by cellDist cells
        shear.append(tuple(fs))                   # YADE's laws add normalForce + shearForce to id2
        mu = i.phys.tangensOfFrictionAngle
        sliding.append(1 if fs.norm() >= (1 - 1e-9) * mu * fn.norm() and fn.norm() > 0 else 0)
    mats = {id(b.material): b.material for b in spheres}
    if len(mats) != 1:
        raise SystemExit(f"{path}: the spheres have {len(mats)} materials; granstiff imports one")
    mat = next(iter(mats.values()))
    with h5py.File(path + ".tmp", "w") as f:
        f["positions"] = np.array([tuple(b.state.pos) for b in spheres])
        f["radii"] = np.array([b.shape.radius for b in spheres])
        f["cell"] = np.array(O.cell.hSize).T      # hSize's columns are the cell vectors; rows here
        f["velocities"] = np.array([tuple(b.state.vel) for b in spheres])
        f["angular_velocities"] = np.array([tuple(b.state.angVel) for b in spheres])
        f["ids"] = np.array([b.id for b in spheres], dtype=np.int64)
        if pairs:
            f["contacts/pairs"] = np.array(pairs, dtype=np.int64)
            f["contacts/shifts"] = np.array(shifts, dtype=np.int64)
            f["contacts/tangential_forces"] = np.array(shear)
            f["contacts/sliding"] = np.array(sliding, dtype=np.uint8)
    os.replace(path + ".tmp", path)
    young, poisson = mat.young, mat.poisson
    with open(path + ".material.toml.tmp", "w") as t:
        t.write("# The spheres' material, from YADE's FrictMat (G = E / (2 (1 + nu)))\n[material]\n")
        t.write(f"shear_modulus = {young / (2 * (1 + poisson))!r}\npoisson = {poisson!r}\ndensity = {mat.density!r}\n")
        t.write(f"# friction = tan(frictionAngle) = {math.tan(mat.frictionAngle)!r} (pass it as --friction)\n")
    os.replace(path + ".material.toml.tmp", path + ".material.toml")
    print(f"{path}: {len(spheres)} spheres, {len(pairs)} interactions; friction {math.tan(mat.frictionAngle):.6g}")


# Run as `yade -n -x granstiff_yade_export.py SCENE OUT` (not when exec'd from another script).
if __name__ == "__main__" and sys.argv and os.path.basename(sys.argv[0]).endswith("yade_export.py"):
    if len(sys.argv) != 3:
        raise SystemExit("usage: yade -n -x granstiff_yade_export.py SCENE.yade[.gz] OUT.h5")
    from yade import O

    O.load(sys.argv[1])
    write_granstiff_arrays(sys.argv[2])
