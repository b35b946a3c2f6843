"""`granstiff inspect --json` of a star-point checkpoint carries the star-point fields, and they
agree with the file and with the observables of the same checkpoint."""
import json
import subprocess
import sys

import h5py

granstiff, checkpoint, index = sys.argv[1], sys.argv[2], int(sys.argv[3])
j = json.loads(subprocess.run([granstiff, "inspect", checkpoint, "--json"], check=True, capture_output=True,
                              text=True).stdout)
sp = j["star_point"]
for key in ("index", "gamma", "gamma_over_phi0", "pressure", "q", "volume_strain", "phi0", "phi0_overlaps"):
    assert key in sp, f"star_point.{key} missing: {sp}"
assert sp["index"] == index, sp
assert j["label"] == f"star-{index}", j["label"]
assert sp["q"] == j["q"] and sp["pressure"] == j["pressure"], (sp, j["q"], j["pressure"])
assert abs(sp["gamma_over_phi0"] * sp["phi0"] - sp["gamma"]) <= 1e-12 * max(abs(sp["gamma"]), 1e-300), sp
with h5py.File(checkpoint, "r") as f:
    assert f["/observables/star_point/index/value"][()] == index
    assert f["/observables/star_point/gamma/value"][()] == sp["gamma"]
text = subprocess.run([granstiff, "inspect", checkpoint], check=True, capture_output=True, text=True).stdout
assert f"star point           #{index}" in text, text
print("inspect --json: star-point fields present and consistent")
