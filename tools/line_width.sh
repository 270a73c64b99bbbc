#!/usr/bin/env bash
# rustfmt leaves alone any item it cannot fit in max_width (a long string
# literal, a long macro line): `cargo fmt --check` then passes over code it
# never formatted. Stable rustfmt has no error_on_line_overflow, so CI
# checks the width itself: no line of a tracked .rs file over 120
# characters (rustfmt.toml's max_width; characters, as rustfmt counts them,
# not bytes: `·` and `ω` are one each).
set -euo pipefail
cd "$(dirname "$0")/.."
max=120
bad=$(git ls-files -z '*.rs' | xargs -0 perl -CSD -ne \
  'print "$ARGV:$.: ", length($_) - 1, " characters\n" if length($_) - 1 > '"$max"'; close ARGV if eof')
if [ -n "$bad" ]; then
  echo "lines over $max characters (rustfmt skips what it cannot fit; shorten them):" >&2
  echo "$bad" >&2
  exit 1
fi
echo "line width: every .rs line within $max characters"
