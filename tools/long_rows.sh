#!/usr/bin/env bash
# Every output row of a long run is there (issue 11): 600 s at TSTEP =
# 0.1 ms is 6,000,001 rows. Output times were once accumulated, and from
# t = 512 s (where an ulp of t exceeds 1e-9·TSTEP, the snap tolerance) the
# rows next to the pulse's breakpoints were lost: 5,999,473 were written.
# Now t_k = k·TSTEP from the step counter; this checks that row k is the
# time k·1e-4 for every k. Needs the release binary (6M steps: seconds, not
# the minutes of a debug build), so CI runs it beside tools/golden.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${RCFSIM:-target/release/rcfsim}
[ -x "$bin" ] || cargo build --release --quiet
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"$bin" run tests/long/rc_pulse_6m_rows.cir -o "$out" --quiet
# Row k (k = 0 on the line after the header) must hold the time k·1e-4,
# compared as numbers (awk reads the decimal text to the nearest double).
awk -F, 'NR == 1 { next }
  { k = NR - 2; t = $1 + 0; want = k / 10000
    if (t != want) { printf "long_rows: row %d has time %s, expected %.17g\n", k, $1, want; bad = 1; exit 1 } }
  END { if (bad) exit 1
        if (NR - 1 != 6000001) { printf "long_rows: %d rows, expected 6000001\n", NR - 1; exit 1 }
        printf "long_rows: all 6000001 rows, each at k*0.1 ms\n" }' "$out"
