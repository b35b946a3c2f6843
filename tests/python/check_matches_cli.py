"""The module's static solve of a checkpoint equals `granstiff solve --json` on it, case by case.

usage: check_matches_cli.py GRANSTIFF CHECKPOINT...
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py

import numpy as np

import granstiff

exe, checkpoints = sys.argv[1], sys.argv[2:]
cases = [  # (CLI arguments, module arguments)
    (["--contacts", "frozen"], dict(contacts="frozen")),
    (["--contacts", "frozen", "--geometric", "off"], dict(contacts="frozen", geometric=False)),
    (["--contacts", "sliding", "--direction", "loading"], dict(contacts="sliding", direction="loading")),
    (["--contacts", "sliding", "--direction", "unloading"], dict(contacts="sliding", direction="unloading")),
]


def raises_value_error(f, *args, **kw):
    try:
        f(*args, **kw)
    except ValueError as e:
        return e
    raise AssertionError(f"{f.__name__} did not raise ValueError")


def rel(a, b):
    return np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b)


for path in checkpoints:
    net = granstiff.read_network(path)
    assert net.n_contacts > 0 and net.friction > 0, (path, net)
    for cli_args, kw in cases:
        cli = json.loads(subprocess.run([exe, "solve", path, "--json", *cli_args], check=True,
                                        capture_output=True, text=True).stdout)
        s = granstiff.solve(net, **kw)
        what = f"{path} {' '.join(cli_args)}"
        assert s.A.shape == (3, 3, 3, 3) and s.A_mandel.shape == (6, 6), what
        assert rel(s.A_mandel, cli["A_mandel"]) <= 1e-12, (what, rel(s.A_mandel, cli["A_mandel"]))
        assert rel(s.A, cli["A"]) <= 1e-12, what
        assert abs(s.major_symmetry_defect - cli["major_symmetry_defect"]) <= 1e-12 * max(cli["major_symmetry_defect"], 1e-300), what
        ti = s.ti
        for name, value in cli["ti_constants"].items():
            assert abs(ti[name] - value) <= 1e-12 * abs(value), (what, name, ti[name], value)
        assert s.n_sliding == cli["n_sliding"], what
        assert s.report["n_contacts"] == cli["n_contacts"] == net.n_contacts, what
        print(f"{what}: |dA|/|A| = {rel(s.A_mandel, cli['A_mandel']):.1e}, defect {s.major_symmetry_defect:.3e}")
    # The affine estimate is the solve's affine tensor; the pair estimate relaxes part of the way.
    for kw in [dict(contacts="frozen"), dict(contacts="sliding", direction="loading")]:
        s = granstiff.solve(net, **kw)
        affine = granstiff.estimate(net, theory="affine", **kw)
        assert rel(affine.A, s.A_affine) <= 1e-10, (path, kw, rel(affine.A, s.A_affine))
        pair = granstiff.estimate(net, theory="pair", **kw)
        assert rel(pair.A, s.A_affine) > 1e-3 and rel(pair.A, s.A) > 1e-3, (path, kw)
        assert np.linalg.norm(pair.A) < np.linalg.norm(s.A_affine), (path, kw)
    assert "theory" in str(raises_value_error(granstiff.estimate, net, theory="bogus"))
    # The network's arrays are the checkpoint's: the Love-Weber stress from them is the solve's.
    f = net.normal_force[:, None] * net.normal + net.tangential_force
    sigma = -np.einsum("ci,cj->ij", f, net.branch) / net.volume
    assert rel(0.5 * (sigma + sigma.T), net.stress()) <= 1e-12, path
    assert net.positions.shape == (net.n_particles, 3) and net.pairs.shape == (net.n_contacts, 2)
    assert np.all(net.overlap > 0) and np.all(net.normal_force > 0)
    # mu = 0 reads the same state without friction: no tangential stiffness or force.
    frictionless = granstiff.read_network(path, mu=0)
    assert frictionless.friction == 0 and not frictionless.tangential_stiffness.any()
    assert not frictionless.tangential_force.any() and frictionless.n_contacts == net.n_contacts

# `solve --out` stores the same A, with its unit.
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "solve.h5")
    subprocess.run([exe, "solve", checkpoints[0], "--out", out], check=True, capture_output=True)
    s = granstiff.solve(granstiff.read_network(checkpoints[0]))
    with h5py.File(out, "r") as h:
        for name in ["A", "A_affine", "A_mandel", "A_affine_mandel"]:
            unit = h[name].attrs["unit"]
            assert (unit.decode() if isinstance(unit, bytes) else unit) == "Pa", (name, unit)
        assert rel(s.A, h["A"][()]) <= 1e-12 and rel(s.A_mandel, h["A_mandel"][()]) <= 1e-12
print("solve --out: A as the module's, unit Pa")
