#!/bin/sh
# Retakes every screenshot in screenshots/ from real runs of the release build under Xvfb
# (apt-get install -y --no-install-recommends xvfb xauth libgl1-mesa-dri libegl1 mesa-vulkan-drivers).
# The metamer-set views are set up by the session files in screenshots/sessions/.
set -eu
cd "$(dirname "$0")/.."
cargo build --release
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
run() { xvfb-run -a -s "-screen 0 1600x1000x24" target/release/metamer "$@"; }
run --screenshot screenshots/main.png
run --region 10,400,600,110 --screenshot screenshots/region.png
run --view slices --screenshot screenshots/slices.png
run --view compare --screenshot screenshots/compare.png
run --view body --body-centre --screenshot screenshots/body.png
run assets/cubes/ces99.hdr --region 0,0,12,6 --screenshot screenshots/spectral_region.png
for s in envelope mismatch xy ab error_map error_map_plausible; do
    run --session "screenshots/sessions/$s.json" --screenshot "screenshots/$s.png"
done
photo="${TMPDIR:-/tmp}/photo_4096x2048.png"
[ -f "$photo" ] || cargo run --release --example bench_images -- "$(dirname "$photo")"
run "$photo" --view slices --screenshot screenshots/slices_photo.png
