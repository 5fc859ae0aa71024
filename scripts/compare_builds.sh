#!/usr/bin/env bash
# Two builds of Metamer timed in one sitting, alternately, so that a shared machine's drift falls
# on both: `cargo bench --bench solve` (the ColorChecker and the 20 000-colour batch), then five
# rounds of the whole process under /usr/bin/time for 3 slices of the 4096×2048 photo-like PNG and
# the 20 000-colour .npy → .npz batch. Prints each side's criterion lines and the medians of wall
# time and peak RSS. Release builds, no GUI needed.
#
#   scripts/compare_builds.sh BEFORE_TREE AFTER_TREE [WORKDIR]
#
# Each tree is a checkout (e.g. `git worktree add ../before 4a73591`); WORKDIR (default
# target/compare-builds in AFTER_TREE) receives the generated inputs.
set -euo pipefail
before="$(cd "$1" && pwd)"
after="$(cd "$2" && pwd)"
work="${3:-$after/target/compare-builds}"
mkdir -p "$work"
for tree in "$before" "$after"; do
  (cd "$tree" && cargo build --release --quiet --no-default-features \
    && cargo bench --quiet --no-default-features --bench solve --no-run)
done
(cd "$after" && cargo build --release --quiet --no-default-features --example bench_images \
  --example batch_colours)
"$after/target/release/examples/bench_images" "$work" >/dev/null
"$after/target/release/examples/batch_colours" "$work" 20000 >/dev/null
bench_of() { ls -t "$1"/target/release/deps/solve-* | grep -v '\.d$' | head -1; }
for side in before after; do
  tree=$([ $side = before ] && echo "$before" || echo "$after")
  echo "== $side ($(git -C "$tree" rev-parse --short HEAD)): cargo bench --bench solve"
  (cd "$tree" && "$(bench_of "$tree")" --bench 'colorchecker|batch' --warm-up-time 2 \
    --measurement-time 8 --noplot 2>&1 | grep -E "^[a-z_/0-9]+$|time:")
done
: > "$work/times.txt"
for i in 1 2 3 4 5; do
  for side in before after; do
    tree=$([ $side = before ] && echo "$before" || echo "$after")
    bin="$tree/target/release/metamer"
    /usr/bin/time -f "$side: 3 slices, 4096×2048 PNG|%e|%M" "$bin" slices \
      --image "$work/photo_4096x2048.png" --wavelengths 450,550,650 --out "$work/s3_$side" \
      --bits 8 --quiet >/dev/null 2>>"$work/times.txt"
    /usr/bin/time -f "$side: 20 000 colours, .npy → .npz|%e|%M" "$bin" reconstruct \
      --rgb-file "$work/colours.npy" --out "$work/out_$side.npz" 2>>"$work/times.txt"
  done
done
echo "| whole process, median of 5 | wall s | peak RSS MiB |"
echo "| --- | ---: | ---: |"
cut -d'|' -f1 "$work/times.txt" | sort -u | while read -r label; do
  rows=$(grep -F "$label|" "$work/times.txt")
  wall=$(echo "$rows" | cut -d'|' -f2 | sort -n | sed -n 3p)
  rss=$(echo "$rows" | cut -d'|' -f3 | sort -n | sed -n 3p)
  awk -v l="$label" -v t="$wall" -v m="$rss" 'BEGIN { printf "| %s | %.2f | %.1f |\n", l, t, m / 1024 }'
done
