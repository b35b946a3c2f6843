"""An FCC lattice built from NumPy arrays: every particle is a centre of symmetry, so the response
is affine and, without the prestress terms, the closed form from the Hertz-Mindlin springs of one
contact: A1111 = sqrt(2) (K_N + K_T) / d, A1122 = (K_N - K_T) / (sqrt(2) d), A2323 = (K_N + K_T) / (sqrt(2) d)
with d the nearest-neighbour distance."""
import itertools

import numpy as np

import granstiff

G, nu = 29e9, 0.2
R = 1e-4
d = 2 * R * (1 - 1e-3)   # overlap 2e-3 R
a = d * np.sqrt(2)       # cubic lattice constant
cells = 2
basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
positions = np.array([(np.array(c) + b) * a for c in itertools.product(range(cells), repeat=3) for b in basis])
n = len(positions)
H = np.eye(3) * cells * a
pairs, shifts = [], []
for i in range(n):
    for j in range(n):
        for s in itertools.product((-1, 0, 1), repeat=3):
            if (i, s) == (j, (0, 0, 0)):
                continue
            l = positions[j] + H @ np.array(s) - positions[i]
            # each contact once: i < j, or i == j with the first non-zero shift positive
            if abs(np.linalg.norm(l) - d) < 1e-6 * d and (i < j or (i == j and s > (0, 0, 0))):
                pairs.append((i, j))
                shifts.append(s)
pairs, shifts = np.array(pairs), np.array(shifts)
assert len(pairs) == 6 * n, len(pairs)

# Hertz-Mindlin by hand: E* = G / (1 - nu), G* = G / (2 (2 - nu)), contact radius sqrt(R_eff delta).
delta, R_eff = 2 * R - d, R / 2
a_c = np.sqrt(R_eff * delta)
K_N, K_T = 2 * G / (1 - nu) * a_c, 8 * G / (2 * (2 - nu)) * a_c
f_N = 4 / 3 * G / (1 - nu) * np.sqrt(R_eff) * delta ** 1.5


def closed_form(K_N, K_T):
    A = np.zeros((3, 3, 3, 3))
    c11, c12, c44 = np.sqrt(2) * (K_N + K_T) / d, (K_N - K_T) / (np.sqrt(2) * d), (K_N + K_T) / (np.sqrt(2) * d)
    for i, j in itertools.product(range(3), repeat=2):
        A[i, i, j, j] = c11 if i == j else c12
        if i != j:
            A[i, j, i, j] = A[i, j, j, i] = c44
    return A


def rel(x, y):
    return np.linalg.norm(x - y) / np.linalg.norm(y)


material = granstiff.Material(shear_modulus=G, poisson=nu)
for mu, k_t in [(0.0, 0.0), (0.5, K_T)]:
    net = granstiff.network_from_arrays(positions, np.full(n, R), H, pairs, shifts, material=material, mu=mu)
    assert net.n_contacts == 6 * n and abs(net.normal_stiffness[0] - K_N) <= 1e-12 * K_N
    assert abs(net.normal_force[0] - f_N) <= 1e-12 * f_N
    assert abs(net.tangential_stiffness[0] - k_t) <= 1e-12 * K_T
    s = granstiff.solve(net, geometric=False)
    expected = closed_form(K_N, k_t)
    print(f"mu = {mu}: |A - closed|/|closed| = {rel(s.A, expected):.2e}, |A - A_affine|/|A| = {rel(s.A, s.A_affine):.2e}")
    assert rel(s.A, expected) < 1e-8, rel(s.A, expected)
    assert rel(s.A, s.A_affine) < 1e-8
    assert s.major_symmetry_defect < 1e-12 and granstiff.major_symmetry_defect(s.A) < 1e-12
    # Mandel: sqrt(2) per shear index; the TI constants of a cubic tensor are its own components.
    assert abs(s.A_mandel[3, 3] - 2 * s.A[1, 2, 1, 2]) <= 1e-12 * s.A_mandel[3, 3]
    assert abs(s.A_mandel[0, 3] - np.sqrt(2) * s.A[0, 0, 1, 2]) <= 1e-12 * s.A_mandel[0, 0]
    assert rel(granstiff.to_mandel(s.A), s.A_mandel) < 1e-15
    # A cubic tensor is not transversely isotropic: its closest TI tensor is the module's
    # projection of the closed form.
    ti, ti_expected = s.ti, granstiff.transverse_isotropy(expected, major_symmetric=True)
    assert ti["distance"] > 1e-3
    for name in ["A1111", "A3333", "A1122", "A1133", "A2323", "A1212", "distance"]:
        assert abs(ti[name] - ti_expected[name]) < 1e-8 * abs(ti_expected[name]), (name, ti[name], ti_expected[name])
    # Every theoretical estimate is exact here: no particle moves off the affine field.
    for theory in ["affine", "pair", "statistical", "statistical_isotropic"]:
        e = granstiff.estimate(net, theory=theory, geometric=False)
        assert rel(e.A, expected) < 1e-8, (theory, rel(e.A, expected))
        assert e.A_mandel.shape == (6, 6) and e.major_symmetry_defect < 1e-10, theory
    # With the prestress terms the response stays affine by symmetry, and the terms are there.
    g = granstiff.solve(net, geometric=True)
    assert rel(g.A, g.A_affine) < 1e-8 and rel(g.A, s.A) > 1e-5
    # An iterative solve to a tolerance lands near the exact one.
    it = granstiff.solve(net, geometric=False, solver="iterative", tolerance=1e-10)
    assert rel(it.A, s.A) < 1e-6, rel(it.A, s.A)
    # Isotropic pressure of the lattice: p = 12 f_N d / (6 V_particle), V_particle = a^3 / 4.
    p = 12 * f_N * d / 6 / (a ** 3 / 4)
    assert abs(s.pressure - p) <= 1e-10 * p, (s.pressure, p)

# An isotropic tensor is its own TI projection: A1111 = lambda + 2 G, A1122 = A1133 = lambda, A2323 = G.
lam, mu_s = 3e9, 2e9
iso = np.einsum("ij,kl->ijkl", np.eye(3), np.eye(3)) * lam + mu_s * (
    np.einsum("ik,jl->ijkl", np.eye(3), np.eye(3)) + np.einsum("il,jk->ijkl", np.eye(3), np.eye(3)))
ti = granstiff.transverse_isotropy(iso)
for name, value in [("A1111", lam + 2 * mu_s), ("A3333", lam + 2 * mu_s), ("A1122", lam), ("A1133", lam),
                    ("A3311", lam), ("A2323", mu_s), ("A1212", mu_s)]:
    assert abs(ti[name] - value) < 1e-12 * value, (name, ti[name], value)
assert ti["distance"] < 1e-14 and granstiff.major_symmetry_defect(iso) < 1e-15
# A non-symmetric one: the defect is ||A - A^T|| / ||A|| of the 81 components.
skew = iso.copy()
skew[0, 0, 2, 2] += 1e9
skew[1, 1, 2, 2] += 1e9
want = np.linalg.norm(skew - skew.transpose(2, 3, 0, 1)) / np.linalg.norm(skew)
assert abs(granstiff.major_symmetry_defect(skew) - want) < 1e-12 * want
assert abs(granstiff.transverse_isotropy(skew)["A1133"] - (lam + 1e9)) < 1e-6 * lam
print("isotropic and non-symmetric tensors: TI constants and defect as constructed")

# Sliding: every contact carries f_T = mu f_N along a direction perpendicular to its normal and is
# flagged at the cap. Loading keeps them sliding (a non-symmetric tangent: A loses major symmetry),
# unloading makes them stick (the frozen answer of the same network).
mu = 0.5
normals = np.array([positions[j] + H @ s - positions[i] for (i, j), s in zip(pairs, shifts)]) / d
t = np.cross(normals, [0.3, 0.5, 0.8])
t /= np.linalg.norm(t, axis=1)[:, None]
net = granstiff.network_from_arrays(positions, np.full(n, R), H, pairs, shifts, material=material, mu=mu,
                                    tangential_force=mu * f_N * t, sliding=np.ones(len(pairs), bool))
assert net.sliding.all() and abs(np.linalg.norm(net.tangential_force[0]) - mu * f_N) <= 1e-12 * f_N
for geometric in (False, True):
    loading = granstiff.solve(net, contacts="sliding", direction="loading", geometric=geometric)
    unloading = granstiff.solve(net, contacts="sliding", direction="unloading", geometric=geometric)
    frozen = granstiff.solve(net, contacts="frozen", geometric=geometric)
    print(f"sliding FCC, prestress {geometric}: defect loading {loading.major_symmetry_defect:.3e}, "
          f"unloading {unloading.major_symmetry_defect:.3e}, {loading.n_sliding} sliding")
    assert loading.n_sliding == net.n_contacts and unloading.n_sliding == 0
    assert loading.major_symmetry_defect > 1e-3
    assert rel(unloading.A, frozen.A) <= 1e-12
    assert rel(loading.A, frozen.A) > 1e-3
    if not geometric:
        assert unloading.major_symmetry_defect < 1e-12
