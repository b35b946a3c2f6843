#!/usr/bin/python3
"""End-to-end test of `granstiff pipeline` on the tiny triaxial scene (250 spheres, 3 star points).

usage: check_pipeline.py GRANSTIFF TINY_TRIAXIAL_SCENE OTHER_SCENE SCRATCH_DIR
- two seeds: results.csv has 2 x 3 x (cases) rows and the documented columns; results.h5 holds the same
  table and every tensor; report.md names every star point and states the two claims (loading: for the
  contacts at the cap kept sliding and, as --consistent auto runs it at this size, with the active set iterated);
- the theory's estimates beside the frozen, sliding loading and unloading solves (estimates.csv, results.h5,
  the accuracy table's pair and statistical rows), their errors against the solve recomputed from the tensors,
  and the per-star-point verdicts on theory against solve consistent with the numbers they state;
- a second run reuses the checkpoints (log line; the star checkpoints are not rewritten);
- bad input (missing scene, scene without a triaxial stage, --out a file, DIR of another scene) is a
  one-line error and a non-zero exit.
"""
import csv
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

exe, scene, other_scene, scratch = sys.argv[1:5]
out = os.path.join(scratch, "pipeline-tiny")
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
env = dict(os.environ, OMP_NUM_THREADS="1")


def run(*args, ok=True):
    p = subprocess.run([exe, "pipeline", *args], capture_output=True, text=True, env=env)
    if ok and p.returncode != 0:
        sys.exit(f"pipeline {args} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}")
    if not ok and p.returncode == 0:
        sys.exit(f"pipeline {args} should have failed:\n{p.stdout}")
    return p


p = run(scene, "--out", out, "--seeds", "2", "--threads", "1", "--compare-tolerances", "0,1e-2")
assert p.stdout.count(": simulating") == 2, p.stdout
stars, seeds = 3, [5, 6]
# 250 spheres: --consistent auto runs the active-set iteration as a case of its own.
cases = ["frozen", "frozen_geometric_off", "sliding_loading", "sliding_loading_consistent", "sliding_unloading",
         "sliding_loading_flags", "sliding_loading_tol0.01"]
with open(os.path.join(out, "results.csv"), newline="") as f:
    rows = list(csv.DictReader(f))
assert len(rows) == len(seeds) * stars * len(cases), len(rows)
for col in ["seed", "star_index", "gamma_over_phi0", "case", "A1111", "A3333", "A1122", "A1133", "A3311", "A2323",
            "A1212", "major_symmetry_defect", "ti_distance", "n_sliding", "wall_time", "cap_tolerance"]:
    assert col in rows[0], (col, list(rows[0]))
assert sorted({int(float(r["seed"])) for r in rows}) == seeds
assert sorted({int(float(r["star_index"])) for r in rows}) == list(range(stars))
assert {r["case"] for r in rows} == set(cases), {r["case"] for r in rows}
for r in rows:
    assert float(r["A3333"]) > 0 and float(r["A1111"]) > 0, r
    if r["case"] == "frozen_geometric_off":
        assert float(r["major_symmetry_defect"]) < 1e-8, r
    # Only the _consistent case iterates the active set; the others keep their assumed states.
    assert r["consistent"] in ("0", "1"), r["consistent"]
    assert (r["consistent"] == "1") == (r["case"] == "sliding_loading_consistent"), (r["case"], r["consistent"])
    if r["case"].startswith("sliding_loading") and r["case"] != "sliding_loading_consistent":
        assert int(float(r["solves"])) == 1, r
with h5py.File(os.path.join(out, "results.h5"), "r") as h:
    assert h["table/case"].shape == (len(rows),)
    assert h["seed-5/star-2/sliding_loading/A_mandel"].shape == (6, 6)
    assert h["seed-6/star-0/frozen/A"].shape == (3, 3, 3, 3)
    assert "run" in h.attrs and "report" in h["seed-5/star-1/frozen"].attrs
    # SI units on every dimensional dataset; none on counts and ratios.
    for name, unit in [("table/pressure", "Pa"), ("table/q", "Pa"), ("table/A1133", "Pa"), ("table/A3311_raw", "Pa"),
                       ("table/bulk_modulus", "Pa"), ("table/wall_time", "s"), ("table/t_solves", "s"),
                       ("seed-5/star-2/sliding_loading/A_mandel", "Pa"), ("seed-6/star-0/frozen/A", "Pa")]:
        got = h[name].attrs.get("unit")
        assert (got.decode() if isinstance(got, bytes) else got) == unit, (name, got)
    assert "unit" not in h["table/n_contacts"].attrs and "unit" not in h["table/major_symmetry_defect"].attrs
    h5_verdicts = json.loads(h.attrs["verdicts"])
# The claims are decided by the pipeline (verdicts.json), the report only formats them.
with open(os.path.join(out, "verdicts.json")) as f:
    verdicts = json.load(f)
assert verdicts == h5_verdicts
assert verdicts["seeds"] == len(seeds)
ms = verdicts["major_symmetry"]
assert [x["star"] for x in ms["stars"]] == list(range(stars)), ms
assert ms["defect_off_max"] < 1e-8 and ms["supported"] == (ms["defect_on_max"] < 1e-2 and
                                                           ms["relative_difference_max"] < 1e-2), ms
assert [c["case"] for c in verdicts["loading"]] == ["sliding_loading", "sliding_loading_consistent"], verdicts
names = {"beyond_scatter", "significant", "not_distinguishable"}
for claim in verdicts["loading"]:
    assert [x["star"] for x in claim["stars"]] == list(range(stars)), claim
    for x in claim["stars"]:
        assert x["verdict"] in names and x["t95"] == 12.71, x  # two packings: 1 degree of freedom
        assert (abs(x["t"]) > x["t95"]) == (x["verdict"] != "not_distinguishable"), x
        assert x["verdict_text"].startswith("differ") == (x["verdict"] != "not_distinguishable"), x
        assert x["verdict"] != "beyond_scatter" or abs(x["d_mean"]) > x["A1133_sd"], x
    sheared = [x for x in claim["stars"] if x["gamma_over_phi0"] > 0]
    assert claim["n_sheared"] == len(sheared) >= stars - 2, claim
    assert claim["n_beyond_scatter"] == sum(x["verdict"] == "beyond_scatter" for x in sheared), claim
report = open(os.path.join(out, "report.md")).read()
for k in range(stars):
    assert f"\n| {k} | " in report, f"star {k} missing from report.md"
for claim in verdicts["loading"]:
    for x in claim["stars"]:
        assert f"| {x['verdict_text']} |" in report, (claim["case"], x)
for text in ["μ = 1 (frozen)", "A1133 ≠ A3311", "accuracy hook", "## Timing", "figures/constants.png",
             "(contacts at the cap kept sliding, `sliding_loading`)",
             "(active set iterated per column, `sliding_loading_consistent`)"]:
    assert text in report, text
# The accuracy-against-time table of star 1 (first seed): errors against the frozen direct solve.
with open(os.path.join(out, "accuracy.csv"), newline="") as f:
    acc = list(csv.DictReader(f))
methods = [r["method"] for r in acc]
assert methods[:2] == ["affine (Voigt)", "direct"] and methods.count("bicgstab") == 3, methods
assert sum(m.startswith("DEM probes") for m in methods) == 3, methods
err = {(r["method"], r["setting"]): float(r["error"]) for r in acc}
assert [float(r["error"]) for r in acc if r["method"] == "direct"] == [0.0], acc
it = [float(r["error"]) for r in acc if r["method"] == "bicgstab"]  # tolerances 1e-4, 1e-7, 1e-10
assert it[2] < 1e-8 and it[2] < it[0], it
assert err[("affine (Voigt)", "no solve")] > 10 * it[0], err  # the fluctuations matter
for r in acc:
    if r["method"].startswith("DEM probes"):
        assert 0 < float(r["error"]) < 0.05 and "NOT CONVERGED" not in r["note"], r
    assert float(r["seconds"]) >= 0, r
assert "seed 5 (`seed-5/star-1.h5`" in report and "figures/accuracy.png" in report, "accuracy section"
for fig in ["constants.png", "a1133_a3311.png", "symmetry_defect.png", "cap_tolerance.png", "path_q.png",
            "accuracy.png"]:
    assert os.path.getsize(os.path.join(out, "figures", fig)) > 1000, fig

# The theory's estimates beside the solves that take the contact states as assumed.
est_cases = ["frozen", "frozen_geometric_off", "sliding_loading", "sliding_unloading"]
estimates = ["affine", "pair", "statistical", "closed_form"]
with open(os.path.join(out, "estimates.csv"), newline="") as f:
    est = list(csv.DictReader(f))
assert len(est) == len(seeds) * stars * len(est_cases) * len(estimates), len(est)
assert {(r["case"], r["estimate"]) for r in est} == {(c, e) for c in est_cases for e in estimates}
for col in ["seed", "star_index", "gamma_over_phi0", "A1133", "A3311", "A3333", "ti_n_constants",
            "major_symmetry_defect", "affine_defect", "fluctuation_defect", "floor", "error", "seconds",
            "inadmissible_fraction"]:
    assert col in est[0], (col, list(est[0]))
with h5py.File(os.path.join(out, "results.h5"), "r") as h:
    for r in est:
        g = h[f"seed-{int(float(r['seed']))}/star-{int(float(r['star_index']))}/{r['case']}"]
        A, Ae = g["A"][()], g[f"estimates/{r['estimate']}/A"][()]
        error = np.linalg.norm(Ae - A) / np.linalg.norm(A)
        assert abs(float(r["error"]) - error) <= 1e-8 * error, (r["case"], r["estimate"], r["error"], error)
        rep = json.loads(g[f"estimates/{r['estimate']}"].attrs["report"])
        assert rep["name"] == r["estimate"] and abs(rep["ti_constants"]["A1133"] - float(r["A1133"])) <= \
            1e-9 * abs(rep["ti_constants"]["A1133"]), (rep["ti_constants"], r["A1133"])
        if r["estimate"] == "affine":  # the solve's own affine tensor
            A_aff = np.array(json.loads(g.attrs["report"])["A_affine"])
            assert np.allclose(Ae, A_aff, rtol=0, atol=1e-12 * np.abs(A_aff).max()), r
        sliding = r["case"] == "sliding_loading" and float(r["n_sliding"]) > 0
        loading = r["case"] == "sliding_loading"
        assert (r["inadmissible_fraction"] != "nan") == (loading and r["estimate"] != "closed_form"), r
        assert 0 < float(r["error"]) < 1 and float(r["seconds"]) > 0, r
        floor, defect = float(r["floor"]), float(r["major_symmetry_defect"])
        assert np.isfinite(floor) and (sliding or floor == defect), r
# The theory against the solve, decided per star point in verdicts.json and stated in the report.
theory = verdicts["theory"]
assert [c["case"] for c in theory] == ["frozen", "sliding_loading"], [c["case"] for c in theory]
for claim in theory:
    assert [x["star"] for x in claim["stars"]] == list(range(stars)), claim
    counts = {}
    for x in claim["stars"]:
        src = {y["source"]: y for y in x["sources"]}
        assert set(src) == {"full", *estimates}, set(src)
        full = src["full"]
        g = [r for r in rows if r["case"] == claim["case"] and int(float(r["star_index"])) == x["star"]]
        d = np.mean([(float(r["A1133"]) - float(r["A3311"])) / float(r["A1133"]) for r in g])
        assert abs(full["d_over_A1133"] - d) <= 1e-7, (full, d)  # results.csv: 10 digits
        for name in estimates:
            y = src[name]
            e = [r for r in est if r["case"] == claim["case"] and r["estimate"] == name
                 and int(float(r["star_index"])) == x["star"]]
            d = np.mean([(float(r["A1133"]) - float(r["A3311"])) / float(r["A1133"]) for r in e])
            assert abs(y["d_over_A1133"] - d) <= 1e-7, (name, y, d)
            five = y["defect_mean"] < 1e-2 and abs(y["d_over_A1133"]) < 1e-2
            assert y["n_constants"] == (5 if five else 6), y
            agrees = y["n_constants"] == full["n_constants"] and (y["n_constants"] == 5 or y["sign"] == full["sign"])
            assert y["agrees_with_solve"] == agrees, (name, y, full)
            assert y["carrier"] == ("affine" if y["affine_defect_mean"] >= y["fluctuation_defect_mean"]
                                    else "fluctuation"), y
            counts.setdefault(name, [0, 0])
            counts[name][0] += agrees
            counts[name][1] += 1
            assert f"{name} {100 * y['d_over_A1133']:+.1f} %" in x["text"], (name, x["text"])
        assert f"| {x['text']} |" in report, x["text"]
    assert {n: [a["n_agree"], a["n_stars"]] for n, a in claim["agreement"].items()} == counts, claim["agreement"]
assert "## The theory beside the solve" in report and "figures/theory_a1133_a3311.png" in report
assert os.path.getsize(os.path.join(out, "figures", "theory_a1133_a3311.png")) > 1000
# The accuracy table's theory rows: the pair estimate relaxes (closer than affine), all cost seconds.
theory_rows = {r["method"]: r for r in acc if r["method"] in ("pair relaxation", "statistical pair", "closed form")}
assert set(theory_rows) == {"pair relaxation", "statistical pair", "closed form"}, methods
for r in theory_rows.values():
    assert 0 < float(r["error"]) < err[("affine (Voigt)", "no solve")] and float(r["seconds"]) > 0, r

# Reuse: the second run does not simulate, and leaves the star checkpoints as they were.
star = os.path.join(out, "seed-5", "star-2.h5")
mtime = os.stat(star).st_mtime_ns
p = run(scene, "--out", out, "--seeds", "2", "--threads", "1", "--compare-tolerances", "0", "--consistent", "off",
        "--accuracy-star", "-1", "--estimates", "none")
assert p.stdout.count("reusing the checkpoints") == 2 and ": simulating" not in p.stdout, p.stdout
assert os.stat(star).st_mtime_ns == mtime
with open(os.path.join(out, "results.csv"), newline="") as f:
    assert "sliding_loading_consistent" not in {r["case"] for r in csv.DictReader(f)}
report = open(os.path.join(out, "report.md")).read()
assert "`--consistent off`" in report
# No accuracy table: no stale accuracy.csv beside this run's pipeline.json, and the report says so.
assert not os.path.exists(os.path.join(out, "accuracy.csv"))
assert "Not measured in this run" in report and "figures/accuracy.png" not in report
# No estimates asked for: none written, and the report says so.
with open(os.path.join(out, "estimates.csv"), newline="") as f:
    assert list(csv.DictReader(f)) == []
assert "Not computed in this run" in report
with open(os.path.join(out, "verdicts.json")) as f:
    assert all(c["stars"] == [] for c in json.load(f)["theory"])

# A run directory from before the consistent case and the accuracy table existed: its sliding_loading
# iterated the active set, and --report-only labels it so.
with open(os.path.join(out, "pipeline.json")) as f:
    old = json.load(f)
del old["consistent"]
for c in old["cases"]:
    if c["name"].startswith("sliding_loading"):
        c["consistent"] = True
with open(os.path.join(out, "pipeline.json"), "w") as f:
    json.dump(old, f)
run(scene, "--out", out, "--report-only")
report = open(os.path.join(out, "report.md")).read()
assert "(active set iterated per column, `sliding_loading`)" in report, "old run's sliding_loading label"
assert "| active-set iteration (`sliding_loading_consistent`) | not recorded |" in report
p = run(scene, "--out", out, "--report-only")
assert "report:" in p.stdout

# A seed folder whose scene.toml is current but one of whose star checkpoints another scene wrote
# (here seed 6's, whose scene text differs in its seed): not reused, an error naming that file.
foreign = os.path.join(scratch, "foreign")
shutil.rmtree(foreign, ignore_errors=True)
shutil.copytree(os.path.join(out, "seed-5"), os.path.join(foreign, "seed-5"))
shutil.copy(os.path.join(out, "seed-6", "star-1.h5"), os.path.join(foreign, "seed-5", "star-1.h5"))
p = run(scene, "--out", foreign, "--seeds", "1", "--threads", "1", ok=False)
assert "seed-5/star-1.h5 is another scene" in p.stderr and "/parameters/scene" in p.stderr, p.stderr
assert "reusing the checkpoints" not in p.stdout, p.stdout

# Bad input.
p = run("/nonexistent/scene.toml", "--out", out, ok=False)
assert "granstiff: error: pipeline: scene /nonexistent/scene.toml: no such file" in p.stderr, p.stderr
p = run(other_scene, "--out", os.path.join(scratch, "other"), ok=False)
assert "has no triaxial stage" in p.stderr, p.stderr
p = run(scene, "--out", out, "--consistent", "sometimes", ok=False)
assert "--consistent" in p.stderr and "sometimes" in p.stderr, p.stderr
p = run(scene, "--out", out, "--accuracy-star", "3", ok=False)
assert "--accuracy-star 3: the scene has 3 star points (0 to 2)" in p.stderr, p.stderr
p = run(scene, "--out", os.path.join(out, "results.csv"), ok=False)
assert "exists and is not a directory" in p.stderr, p.stderr
os.makedirs(os.path.join(scratch, "changed", "seed-5"))
with open(os.path.join(scratch, "changed", "seed-5", "scene.toml"), "w") as f:
    f.write("[scene]\nname = 'something else'\n")
p = run(scene, "--out", os.path.join(scratch, "changed"), ok=False)
assert "is another scene" in p.stderr and "--fresh" in p.stderr, p.stderr
print("pipeline: ok")
