#!/usr/bin/env bash
# What accuracy costs in time on one checkpoint, in one go: the static-solve series (affine,
# direct, iterative; bench_stiff_accuracy) and the DEM probe series (bench_probe_accuracy), merged
# into OUT/accuracy.md and OUT/accuracy.png (bench/accuracy_plot.py), beside the two CSV files.
#   bench/accuracy.sh CHECKPOINT OUT_DIR [--geometric on|off]
# OUT_DIR may be a pipeline run directory: its report includes accuracy.md
# (`granstiff pipeline ... --out OUT_DIR --report-only` rewrites the report).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: bench/accuracy.sh CHECKPOINT OUT_DIR [--geometric on|off]" >&2
  exit 2
fi
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${GRANSTIFF_BIN:-$here/build/bin}"
checkpoint="$1" out="$2"
shift 2
geometric="on"
if [ "${1:-}" = "--geometric" ]; then geometric="$2"; fi
mkdir -p "$out"
"$bin/bench_stiff_accuracy" "$checkpoint" --geometric "$geometric" --csv "$out/accuracy_solve.csv" > "$out/accuracy_solve.md"
"$bin/bench_probe_accuracy" "$checkpoint" --csv "$out/accuracy_probes.csv" --markdown "$out/accuracy_probes.md" > /dev/null
/usr/bin/python3 "$here/bench/accuracy_plot.py" "$out/accuracy_solve.csv" "$out/accuracy_probes.csv" \
  --png "$out/accuracy.png" --md "$out/accuracy.md" --title "$(basename "$checkpoint"): what accuracy costs in time"
