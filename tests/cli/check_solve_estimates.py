"""`granstiff solve --estimates` on a sheared star point: every estimate sits in the JSON beside the
full solve, with finite diagnostics; its error is ||A_est - A|| / ||A|| recomputed from the JSON's
own tensors; the affine estimate is the solve's own affine tensor; `none` gives none, and an unknown
name is refused with a one-line error naming it."""
import json
import math
import subprocess
import sys

import numpy as np

granstiff, checkpoint = sys.argv[1], sys.argv[2]


def solve(*extra):
    out = subprocess.run([granstiff, "solve", checkpoint, "--contacts", "sliding", "--json", *extra], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


j = solve()
A = np.array(j["A"])
est = j["estimates"]
assert list(est) == sorted(["affine", "pair", "statistical", "closed_form"]), list(est)
assert j["n_sliding"] > 0, "the star point should have sliding contacts"
for name, e in est.items():
    assert e["name"] == name
    Ae = np.array(e["A"])
    assert Ae.shape == (3, 3, 3, 3) and np.all(np.isfinite(Ae)), name
    error = np.linalg.norm(Ae - A) / np.linalg.norm(A)
    assert abs(e["error"] - error) <= 1e-9 * error, (name, e["error"], error)
    assert 0 < error < 1, (name, error)  # a real estimate, not the solve itself
    assert e["seconds"] > 0, name
    s = e["symmetry"]
    for key in ("defect", "affine_defect", "fluctuation_defect", "floor"):
        assert s[key] is not None and math.isfinite(s[key]) and s[key] >= 0, (name, key, s)
    assert abs(s["defect"] - e["major_symmetry_defect"]) <= 1e-12, (name, s)
    # The defect of A is that of its affine part plus its fluctuation part, at most.
    assert s["defect"] <= s["affine_defect"] + s["fluctuation_defect"] + 1e-12, (name, s)
    assert e["ti_n_constants"] in (5, 6) and math.isfinite(e["ti_distance"]), name
    for key in ("A1111", "A3333", "A1122", "A1133", "A3311", "A2323", "A1212"):
        assert math.isfinite(e["ti_constants"][key]), (name, key)
    if name != "closed_form":
        adm = e["admissibility"]
        assert adm["n_sliding"] == j["n_sliding"], (name, adm, j["n_sliding"])
        frac = sum(adm["n_stop_sliding"]) / (6 * adm["n_sliding"])
        assert abs(adm["inadmissible_fraction"] - frac) <= 1e-12 and 0 <= frac <= 1, (name, adm)
# The affine estimate is the solve's affine tensor, and carries no fluctuation part.
assert np.allclose(est["affine"]["A"], j["A_affine"], rtol=0, atol=1e-12 * np.abs(A).max())
assert est["affine"]["symmetry"]["fluctuation_defect"] == 0
# The pair estimate relaxes: closer to the solve than the affine one.
assert est["pair"]["error"] < est["affine"]["error"], (est["pair"]["error"], est["affine"]["error"])
# The closed form is isotropic: A1111 = A3333.
cf = est["closed_form"]["ti_constants"]
assert abs(cf["A1111"] - cf["A3333"]) <= 1e-9 * cf["A1111"], cf

assert solve("--estimates", "none")["estimates"] == {}
only = solve("--estimates", "pair")["estimates"]
assert list(only) == ["pair"] and np.allclose(only["pair"]["A"], est["pair"]["A"], rtol=1e-12, atol=0)

bad = subprocess.run([granstiff, "solve", checkpoint, "--estimates", "pair,bogus"], capture_output=True, text=True)
assert bad.returncode != 0 and "bogus" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
print("solve --estimates: every estimate present, finite and consistent with the solve")
