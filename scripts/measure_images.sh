#!/usr/bin/env bash
# Whole-image timings and peak memory of the "Measured" table in docs/images.md: generates the
# 4096×2048 benchmark images, then runs each command under /usr/bin/time -v, three times for the
# 3-slice case (docs/images.md quotes the median), once for the others. Release build, no GUI needed.
#
#   scripts/measure_images.sh [WORKDIR]     (default target/measure-images; needs ~6 GB free for the cubes)
set -euo pipefail
cd "$(dirname "$0")/.."
work="${1:-target/measure-images}"
mkdir -p "$work"
cargo build --release --quiet --example bench_images
cargo build --release --quiet
target/release/examples/bench_images "$work"
png="$work/photo_4096x2048.png"
exr="$work/photo_4096x2048.exr"
bin=target/release/metamer

run() { # label, then the command
  local label="$1"; shift
  /usr/bin/time -f "$label|%e|%M" "$@" >/dev/null 2>>"$work/times.txt"
}
: > "$work/times.txt"
: > "$work/sizes.txt"
for i in 1 2 3; do
  run "3 slices, 8-bit PNG (run $i)" $bin slices --image "$png" --wavelengths 450,550,650 --out "$work/s3" --bits 8 --quiet
done
run "81 slices, 8-bit PNG" $bin slices --image "$png" --wavelengths "$(seq -s, 380 5 780)" --out "$work/s81" --bits 8 --quiet
rm -rf "$work/s81"
run "3 slices, float EXR" $bin slices --image "$exr" --wavelengths 450,550,650 --out "$work/f3" --bits 8 --quiet
run "cube, 8-bit PNG to ENVI" $bin cube --image "$png" --out "$work/cube.hdr" --quiet
echo "cube.raw: $(stat -c %s "$work/cube.raw") bytes" >> "$work/sizes.txt"
rm -f "$work/cube.raw" "$work/cube.hdr"
run "cube, 8-bit PNG to spectral EXR" $bin cube --image "$png" --out "$work/cube.exr" --quiet
echo "cube.exr: $(stat -c %s "$work/cube.exr") bytes" >> "$work/sizes.txt"
rm -f "$work/cube.exr"
echo "| what | wall s | peak RSS MiB |"
echo "| --- | ---: | ---: |"
grep '|' "$work/times.txt" | awk -F'|' '{ printf "| %s | %.2f | %.1f |\n", $1, $2, $3 / 1024 }'
cat "$work/sizes.txt"

# The explorer browsing slices (needs Xvfb: apt-get install -y --no-install-recommends xvfb xauth
# libgl1-mesa-dri libegl1 mesa-vulkan-drivers): its peak RSS on the built-in scene and on the photo,
# each a screenshot run that waits until the slices are computed.
if command -v xvfb-run >/dev/null; then
  export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
  : > "$work/explorer.txt"
  xvfb-run -a -s "-screen 0 1600x1000x24" /usr/bin/time -f "explorer, Slices view, built-in scene|%e|%M" \
    $bin --view slices --screenshot "$work/builtin.png" 2>>"$work/explorer.txt" >/dev/null
  xvfb-run -a -s "-screen 0 1600x1000x24" /usr/bin/time -f "explorer, Slices view, 4096×2048 photo|%e|%M" \
    $bin "$png" --view slices --screenshot "$work/photo.png" 2>>"$work/explorer.txt" >/dev/null
  grep '|' "$work/explorer.txt" | awk -F'|' '{ printf "| %s | %.2f | %.1f |\n", $1, $2, $3 / 1024 }'
fi
