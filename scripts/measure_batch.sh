#!/usr/bin/env bash
# The batch timings of docs/cli.md: `reconstruct` of the same 20 000 colours (examples/batch_colours.rs)
# as CSV in, JSON lines out, and as .npy in, .npz out, each five times under /usr/bin/time; prints
# the median wall time and peak memory of each. Release build, no GUI needed.
#
#   scripts/measure_batch.sh [WORKDIR] [N]     (default target/measure-batch, 20000)
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-target/measure-batch}"
n="${2:-20000}"
mkdir -p "$work"
cargo build --release --quiet --no-default-features --example batch_colours
cargo build --release --quiet --no-default-features
target/release/examples/batch_colours "$work" "$n"
bin=target/release/metamer
: > "$work/times.txt"
for i in 1 2 3 4 5; do
  /usr/bin/time -f "csv in, JSON lines out|%e|%M" $bin reconstruct --rgb-file "$work/colours.csv" \
    > "$work/out.jsonl" 2>> "$work/times.txt"
  /usr/bin/time -f ".npy in, .npz out|%e|%M" $bin reconstruct --rgb-file "$work/colours.npy" \
    --out "$work/out.npz" 2>> "$work/times.txt"
done
echo "| $n colours | median wall s | median peak RSS MiB |"
echo "| --- | ---: | ---: |"
for label in "csv in, JSON lines out" ".npy in, .npz out"; do
  rows=$(grep -F "$label|" "$work/times.txt")
  wall=$(echo "$rows" | cut -d'|' -f2 | sort -n | sed -n 3p)
  rss=$(echo "$rows" | cut -d'|' -f3 | sort -n | sed -n 3p)
  awk -v l="$label" -v t="$wall" -v m="$rss" 'BEGIN { printf "| %s | %.3f | %.1f |\n", l, t, m / 1024 }'
done
