#!/bin/sh
# Run every battery test deck and plot it: CSVs and SVGs go to $1 (default netlists/battery/out).
# Needs a built rcfsim (cargo build --release) and python3 (standard library only).
set -e
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/out}
bin=${RCFSIM:-$here/../../target/release/rcfsim}
mkdir -p "$out"
for d in cc_discharge_46ah cc_cv_charge ocv_test pulse_test internal_resistance; do
    "$bin" run "$here/$d.cir" -o "$out/$d.csv"
    python3 "$here/plot.py" "$d" "$out/$d.csv" "$out/$d.svg"
done
