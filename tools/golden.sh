#!/usr/bin/env bash
# Behaviour-unchanged check for refactors: runs every deck under netlists/
# (CSV) and the flagship bus (JSON with its meta and the energy ledger) and
# compares the SHA-256 of each output with tools/golden.sha256.
#
#   tools/golden.sh check    # exit 1 naming every deck whose output changed
#   tools/golden.sh record   # rewrite tools/golden.sha256 (after a change
#                            # of results that is meant, in its own commit)
#
# RCFSIM (default target/release/rcfsim) is the binary under test.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-check}
bin=${RCFSIM:-target/release/rcfsim}
[ -x "$bin" ] || cargo build --release --quiet
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
list=$out/list
: >"$list"
while IFS= read -r deck; do
  f=$out/$(echo "$deck" | tr '/' '_')
  if ! "$bin" run "$deck" -o "$f.csv" --quiet 2>"$f.err"; then
    echo "golden: $deck failed:" >&2
    cat "$f.err" >&2
    exit 1
  fi
  if [ -f "$f.csv" ]; then
    echo "$(sha256sum <"$f.csv" | cut -d' ' -f1)  $deck" >>"$list"
  else
    # A .step sweep: its case files in case order, then its results table.
    echo "$(cat "$f".case*.csv "$f".results.csv | sha256sum | cut -d' ' -f1)  $deck (sweep)" >>"$list"
  fi
done < <(find netlists -name '*.cir' | LC_ALL=C sort)
bus=netlists/series_hybrid_bus.cir
"$bin" run "$bus" --format json --energy -o "$out/bus.json" --quiet
echo "$(sha256sum <"$out/bus.json" | cut -d' ' -f1)  $bus (json --energy)" >>"$list"
case $mode in
  record)
    cp "$list" tools/golden.sha256
    echo "golden: recorded $(wc -l <"$list") outputs in tools/golden.sha256"
    ;;
  check)
    if diff -u tools/golden.sha256 "$list" >"$out/diff"; then
      echo "golden: $(wc -l <"$list") outputs byte-identical"
    else
      echo "golden: outputs changed (- recorded, + now):" >&2
      grep '^[-+][0-9a-f]' "$out/diff" >&2
      exit 1
    fi
    ;;
  *)
    echo "usage: tools/golden.sh check|record" >&2
    exit 2
    ;;
esac
