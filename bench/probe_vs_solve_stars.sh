#!/usr/bin/env bash
# The issue's check "for the reference scene's star points, the frozen static solve and mu = 1
# probes agree within 1%": `granstiff probe STAR --mu 1 --compare frozen --json` on every
# star-*.h5 of a run directory, one at a time, and one Markdown table of the worst significant
# component (|A_ij| > 5% of max|A|), the whole-tensor difference and the times of both methods.
#   bench/probe_vs_solve_stars.sh RUN_DIR OUT.md [probe options, default --strain 1e-6 --tolerance 1e-7]
# GRANSTIFF_BIN: the folder with granstiff (default build/bin); NICE: the nice level (default 5).
# OMP_WAIT_POLICY defaults to passive: on a loaded machine spinning OpenMP barriers make 2 threads
# several times slower than 1 (bench/README.md, "Reading the 2-thread rows on a busy machine").
set -euo pipefail
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
if [ $# -lt 2 ]; then
  echo "usage: bench/probe_vs_solve_stars.sh RUN_DIR OUT.md [probe options]" >&2
  exit 2
fi
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${GRANSTIFF_BIN:-$here/build/bin}"
run="$1" out="$2"
shift 2
opts=("$@")
if [ ${#opts[@]} -eq 0 ]; then opts=(--strain 1e-6 --tolerance 1e-7); fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
stars=$(ls "$run"/star-*.h5 | sort -V)
[ -n "$stars" ] || { echo "no star-*.h5 in $run" >&2; exit 1; }
for star in $stars; do
  name="$(basename "$star" .h5)"
  echo "$name ..." >&2
  nice -n "${NICE:-5}" "$bin/granstiff" probe "$star" --mu 1 \
    --compare frozen --json "${opts[@]}" > "$tmp/$name.json"
done
/usr/bin/python3 - "$tmp" "$out" "$run" "${opts[*]}" $stars <<'EOF'
import json, os, sys
tmp, out, run, opts, stars = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
rows, worst = [], 0.0
for star in stars:
    name = os.path.basename(star)[:-3]
    j = json.load(open(os.path.join(tmp, name + ".json")))
    s, t = j["static_solve"], j["timings"]
    pre = j.get("prerelaxation", {}).get("seconds", 0.0)
    probe = t["probes"] + t["zero_probe"]
    worst = max(worst, s["worst_significant_component"])
    steps = max(c["steps"] for c in j["columns"])
    rows.append(f"| {name} | {j['n_particles']} | {j['n_contacts']} | {j['pressure'] / 1e3:.1f} | "
                f"{s['worst_significant_component']:.2e} | {s['relative_difference']:.2e} | "
                f"{j['major_symmetry_defect']:.1e} | {s['major_symmetry_defect']:.1e} | {steps} | {pre:.1f} | {probe:.1f} | {s['seconds']:.1f} | "
                f"{(pre + probe) / s['seconds']:.2f} | {'yes' if j['converged'] else 'NO'} |")
with open(out, "w") as f:
    f.write(f"`bench/probe_vs_solve_stars.sh {run} ...`: `granstiff probe STAR --mu 1 --compare frozen {opts}` "
            f"(static solve: frozen, prestress terms on, of the pre-relaxed state the probes start from)\n\n")
    f.write("| star | N | contacts | p kPa | worst significant component | ‖A_p − A_s‖/‖A_s‖ | probe defect | solve defect | "
            "steps (longest column) | pre-relaxation s | probes s | solve s | (pre-relaxation + probes) / solve | converged |\n")
    f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    f.write("\n".join(rows) + "\n\n")
    f.write(f"Worst significant component over all star points: {worst:.2e} "
            f"({'within' if worst < 0.01 else 'NOT within'} 1%).\n")
print(open(out).read())
EOF
