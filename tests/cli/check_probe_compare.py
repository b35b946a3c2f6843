"""`granstiff probe STAR --direction loading --compare sliding` on a star-point checkpoint (mu = 0.4,
contacts on the Coulomb cap): the JSON report carries both comparisons with the static solve
(its consistent active set, and the solve on each column's own probe sliding set) with finite,
consistent numbers and per-column contact counts, and the text summary prints both."""
import json
import math
import subprocess
import sys

granstiff, checkpoint = sys.argv[1], sys.argv[2]
args = [granstiff, "probe", checkpoint, "--direction", "loading", "--compare", "sliding", "--strain", "1e-6",
        "--tolerance", "1e-6", "--threads", "1"]


def finite(x, what):
    assert isinstance(x, (int, float)) and math.isfinite(x), f"{what} = {x!r} is not a finite number"
    return x


j = json.loads(subprocess.run(args + ["--json"], check=True, capture_output=True, text=True).stdout)
assert j["method"] == "DEM probes" and j["options"]["direction"] == "loading", j["options"]
assert j["options"]["mu"] == j["options"]["checkpoint_mu"] == 0.4, j["options"]
assert j["options"]["unload_first"] == 0, "unload-first is for unloading probes only"
n_contacts = j["n_contacts"]
assert n_contacts > 0 and j["n_sliding"] >= 0, (n_contacts, j["n_sliding"])

cols = j["columns"]
assert [c["column"] for c in cols] == ["11", "22", "33", "23", "13", "12"], cols
for c in cols:
    ch = c["contacts"]
    for key in ("contacts_before", "contacts_after", "at_cap_before", "at_cap_after", "slid", "started_sliding",
                "stopped_sliding", "opened", "closed"):
        assert isinstance(ch[key], int) and ch[key] >= 0, (c["column"], key, ch)
    assert ch["contacts_before"] == n_contacts, (ch, n_contacts)
    assert ch["started_sliding"] <= ch["slid"] <= ch["contacts_before"] + ch["closed"], ch
    assert ch["at_cap_before"] == j["n_sliding"], (ch, j["n_sliding"])
    for x in c["stress_change"] + c["drift"]:
        finite(x, f"column {c['column']} stress")
    assert c["converged"], c

ss = j["static_solve"]
assert ss["contacts"] == "sliding" and ss["direction"] == "loading" and ss["consistent"] is True, ss
for key in ("relative_difference", "worst_significant_component", "worst_component_over_max", "seconds"):
    finite(ss[key], f"static_solve.{key}")
assert 0 < ss["relative_difference"] < 1, ss["relative_difference"]
assert len(ss["A_mandel"]) == 6 and all(len(r) == 6 for r in ss["A_mandel"]), ss["A_mandel"]
for row in ss["relative_difference_per_component"]:
    for x in row:
        finite(x, "relative_difference_per_component")
        assert abs(x) <= ss["worst_significant_component"] * (1 + 1e-12), (x, ss["worst_significant_component"])

ps = ss["on_probe_sliding_sets"]
finite(ps["relative_difference"], "on_probe_sliding_sets.relative_difference")
finite(ps["worst_significant_component"], "on_probe_sliding_sets.worst_significant_component")
assert 0 <= ps["relative_difference"] < 1, ps["relative_difference"]
assert [c["column"] for c in ps["columns"]] == ["11", "22", "33", "23", "13", "12"], ps["columns"]
for c, probe_col in zip(ps["columns"], cols):
    assert isinstance(c["n_sliding_probe"], int) and isinstance(c["n_sliding_consistent_solve"], int), c
    # The solve's set is the probe column's own: every pair that slid and still touches.
    assert c["n_sliding_probe"] <= probe_col["contacts"]["slid"], (c, probe_col["contacts"])
    assert c["n_sliding_probe"] + probe_col["contacts"]["closed"] >= probe_col["contacts"]["slid"], (c, probe_col)
    finite(c["relative_difference"], "column relative_difference")
    finite(c["relative_difference_consistent_solve"], "column relative_difference_consistent_solve")

text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
assert "vs static solve of the probed state (sliding, loading, geometric on, consistent)" in text, text
assert "vs the solve on each column's own probe sliding set" in text, text
for name in ("11", "22", "33", "23", "13", "12"):
    assert f" {name} " in text.split("vs the solve on each column's own probe sliding set")[1], (name, text)
print(f"probe --compare sliding: consistent solve {ss['relative_difference']:.2e}, "
      f"probe's sets {ps['relative_difference']:.2e}, per-column counts "
      + " ".join(f"{c['n_sliding_probe']}/{c['n_sliding_consistent_solve']}" for c in ps["columns"]))
