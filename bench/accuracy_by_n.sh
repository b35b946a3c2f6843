#!/usr/bin/env bash
# What accuracy costs in time, by N (issue 5): the frozen case at 1k (quick star 0), 10k (reference
# star 0) and 80k (the reference cell replicated 2x2x2), CG (--geometric off) against CHOLMOD, and
# DEM probes (mu = 1) against the direct solve with the prestress terms (UMFPACK). At 80k the
# reference is the cell's direct solve (a replica has the cell's A) and the replica's own direct
# solve is only predicted (bench_stiff_scaling's fit: --predicted-direct, default 2929 s for CHOLMOD).
#   bench/accuracy_by_n.sh QUICK_STAR REFERENCE_STAR OUT_DIR
# GRANSTIFF_BIN: the folder with the bench programs (default build/bin). Runs one at a time.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: bench/accuracy_by_n.sh QUICK_STAR REFERENCE_STAR OUT_DIR" >&2
  exit 2
fi
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${GRANSTIFF_BIN:-$here/build/bin}"
quick="$1" reference="$2" out="$3"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
mkdir -p "$out"
cg=(--geometric off --repeats 1 --tolerances 1e-2,1e-4,1e-6,1e-8 --preconditioners block-jacobi)
probes=(--sizes 1e-6,1e-7 --tolerances 1e-7,1e-8 --one-sided)
run() { echo "$*" >&2; nice -n "${NICE:-5}" "$@"; }
run "$bin/bench_stiff_accuracy" "$quick" "${cg[@]}" > "$out/cg_1k.md"
run "$bin/bench_probe_accuracy" "$quick" "${probes[@]}" > "$out/probes_1k.md"
run "$bin/bench_stiff_accuracy" "$reference" "${cg[@]}" > "$out/cg_10k.md"
run "$bin/bench_probe_accuracy" "$reference" "${probes[@]}" > "$out/probes_10k.md"
run "$bin/bench_stiff_accuracy" "$reference" "${cg[@]}" --replicate 2,2,2 \
  --predicted-direct "${PREDICTED_DIRECT:-2929}" > "$out/cg_80k.md"
run "$bin/bench_probe_accuracy" "$reference" --replicate 2,2,2 --sizes 1e-6 --tolerances 1e-7 --one-sided \
  > "$out/probes_80k.md"
cat "$out"/cg_1k.md "$out"/probes_1k.md "$out"/cg_10k.md "$out"/probes_10k.md "$out"/cg_80k.md "$out"/probes_80k.md
