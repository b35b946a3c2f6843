"""The documented fields of `granstiff inspect --json` are there, typed and consistent with the file."""
import json
import subprocess
import sys

import h5py

granstiff, checkpoint = sys.argv[1], sys.argv[2]
out = subprocess.run([granstiff, "inspect", checkpoint, "--json"], check=True, capture_output=True, text=True)
j = json.loads(out.stdout)
required = ["n_particles", "n_contacts", "pressure", "q", "solid_fraction", "coordination",
            "coordination_no_rattlers", "n_rattlers", "sliding_fraction", "unbalanced_force_ratio",
            "step", "time"]
missing = [k for k in required if k not in j]
assert not missing, f"missing fields {missing}"
assert j["n_particles"] == 250, j["n_particles"]
assert abs(j["pressure"] / 2e5 - 1) < 1e-3, j["pressure"]
assert j["unbalanced_force_ratio"] <= 1e-3, j["unbalanced_force_ratio"]
assert 0.55 < j["solid_fraction"] < 0.66, j["solid_fraction"]
assert j["label"] == "isotropic"
assert j["friction"] == 0.4
with h5py.File(checkpoint, "r") as f:
    assert f["/connectivity/contacts"].shape == (j["n_contacts"], 2)
    assert f["/particles/grains/radius"].shape == (250,), f["/particles/grains/radius"].shape
# The human summary names the same pressure.
text = subprocess.run([granstiff, "inspect", checkpoint], check=True, capture_output=True, text=True).stdout
assert "pressure p" in text and f"{j['pressure'] / 1e3:.2f} kPa" in text, text
print("inspect --json: all documented fields present and consistent")
