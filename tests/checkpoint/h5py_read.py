#!/usr/bin/python3
"""Reads a checkpoint with h5py (an HDF5 reader independent of ours) and checks the H5MD view:
structure, shapes, units, and that it agrees with the restart state stored beside it."""
import sys

import h5py
import numpy as np


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def text(value):
    """Fixed-length HDF5 strings come back from h5py as bytes."""
    return value.decode() if isinstance(value, bytes) else str(value)


def main(path):
    with h5py.File(path, "r") as f:
        check(f.attrs["granstiff_schema_version"] == 2, "schema version")
        check(list(f["h5md"].attrs["version"]) == [1, 1], "/h5md version must be [1,1]")
        check(text(f["h5md/creator"].attrs["name"]) == "granstiff", "creator name")
        check("name" in f["h5md/author"].attrs, "author name")
        check("version" in f["h5md/modules/units"].attrs, "units module version")

        grains = f["particles/grains"]
        box = grains["box"]
        check(box.attrs["dimension"] == 3, "box dimension")
        boundary = [text(b) for b in box.attrs["boundary"]]
        check(boundary == ["periodic"] * 3, f"boundary {boundary}")

        # Time-dependent elements with one frame: value [1][...], step [1], time [1].
        edges_all = box["edges/value"]
        check(edges_all.shape == (1, 3, 3), f"edges shape {edges_all.shape}")
        check(edges_all.maxshape[0] is None, "value's first dimension must be extensible")
        edges = edges_all[0]
        position = grains["position/value"][0]
        n = position.shape[0]
        check(grains["position/value"].shape == (1, n, 3), "position shape")
        check(grains["position/step"].shape == (1,), "step shape")
        check(text(grains["position/time"].attrs["unit"]) == "s", "time unit")
        for name in ("image", "velocity", "angular_velocity", "force"):
            check(grains[name + "/value"].shape == (1, n, 3), f"{name} shape")
            # step and time are hard links to position's: one time axis.
            check(grains[name + "/step"].id == grains["position/step"].id, f"{name} step link")
        for name in ("radius", "mass", "id"):
            check(grains[name].shape == (n,), f"{name} shape")
        check(grains["id"].dtype == np.int64, "id dtype")

        restart = f["parameters/restart"]
        s = restart["particles/position"][...]
        H = restart["cell"][...]
        # H holds the cell vectors as columns; edges holds them as rows.
        check(np.array_equal(edges, H.T), "edges must be H^T")
        # Cartesian positions are x = H s, i.e. s @ edges with row vectors.
        check(np.allclose(position, s @ edges, rtol=0, atol=1e-15 * np.abs(edges).max()),
              "position must equal reduced positions @ edges")
        check(np.array_equal(grains["image/value"][0], restart["particles/image"][...]), "image")
        check(np.array_equal(grains["radius"][...], restart["particles/radius"][...]), "radius")

        # Connectivity: the touching pairs only, indices into /particles/grains.
        pairs = f["connectivity/contacts"]
        overlap_all = restart["pair_forces/overlap"][...]
        touching = np.flatnonzero(overlap_all > 0)
        nc = len(touching)
        check(nc > 0 and nc < len(overlap_all), "the sample has touching and non-touching pairs")
        check(pairs.shape == (nc, 2), f"pairs shape {pairs.shape}, expected ({nc}, 2)")
        check(f[pairs.attrs["particles_group"]].name == "/particles/grains", "particles_group")
        first = restart["pairs/first"][...]
        second = restart["pairs/second"][...]
        check(np.array_equal(pairs[:, 0], first[touching]), "pairs first")
        check(np.array_equal(pairs[:, 1], second[touching]), "pairs second")

        contacts = f["contacts"]
        check(text(contacts.attrs["tangential_history"]) == "force", "tangential_history")
        check(np.all(contacts["overlap"][...] > 0), "contacts must all overlap")
        check(np.array_equal(contacts["pair_index"][...], touching), "pair_index")
        for name, shape in (("image_shift", (nc, 3)), ("normal", (nc, 3)), ("overlap", (nc,)),
                            ("normal_force", (nc,)), ("tangential_force", (nc, 3)),
                            ("force", (nc, 3)), ("sliding", (nc,)), ("branch", (nc, 3))):
            check(contacts[name].shape == shape, f"/contacts/{name} shape")
        check(contacts["sliding"].dtype == np.uint8, "sliding dtype")
        shift = contacts["image_shift"][...]
        check(np.array_equal(shift, restart["pairs/shift"][...][touching]), "image_shift")
        # The branch is l = H (s_second + shift - s_first), i.e. in row form (...) @ edges.
        ds = s[pairs[:, 1]] + shift - s[pairs[:, 0]]
        check(np.allclose(contacts["branch"][...], ds @ edges, rtol=0,
                          atol=1e-15 * np.abs(edges).max()), "branch")
        check(np.array_equal(contacts["tangential_force"][...],
                             restart["history/tangential_force"][...][touching]), "f_T")

        obs = f["observables"]
        check(obs["stress/value"].shape == (1, 3, 3), "stress shape")
        check(text(obs["stress/value"].attrs["unit"]) == "Pa", "stress unit")
        check(obs["pressure/value"].shape == (1,), "pressure shape")
        check(obs["pressure/step"].id == obs["stress/step"].id, "observables share a time axis")
        F = obs["deformation_gradient/value"][0]
        check(np.allclose(F @ restart["reference_cell"][...], H, rtol=1e-12, atol=0),
              "deformation_gradient = H reference^-1")
        for name in ("index", "gamma", "gamma_over_phi0", "pressure", "q"):
            check(obs["star_point/" + name + "/value"].shape == (1,), f"star_point/{name}")

        scene = f["parameters/scene"]
        check(text(scene[()]).startswith("# a scene"), "scene text")
        check(text(scene.attrs["path"]) == "scenes/example.toml", "scene path")
        for name in ("shear_modulus", "poisson", "density", "friction"):
            check(name in f["parameters/material"].attrs, f"material {name}")
        for name in ("version", "git_hash", "build_flags", "hdf5_version", "eigen_version",
                     "schema_version"):
            check(name in f["parameters/provenance"].attrs, f"provenance {name}")

        # Every numeric dataset carries an H5MD unit.
        missing = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiu" and "unit" not in obj.attrs:
                missing.append(name)

        f.visititems(visit)
        check(not missing, f"datasets without a unit attribute: {missing}")
    print(f"{path}: H5MD view consistent with the restart state")


if __name__ == "__main__":
    main(sys.argv[1])
