#!/usr/bin/env bash
# Measures the explorer's responsiveness under Xvfb (docs/explorer.md, "Responsiveness"):
#  1. idle CPU: the open app on the built-in scene, after its first pick has converged;
#  2. UI-thread time per frame while a 512×512 region of distinct colours solves in the background.
# Needs: apt-get install -y --no-install-recommends xvfb xauth libgl1-mesa-dri libegl1 mesa-vulkan-drivers
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin metamer --example noise_image
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export XDG_RUNTIME_DIR="$tmp"

echo "== idle CPU (built-in scene, 10 s after a 5 s settle)"
xvfb-run -a -s "-screen 0 1600x1000x24" target/release/metamer > "$tmp/idle.log" 2>&1 &
sleep 5
pid=$(pgrep -n -f 'target/release/metamer$' || true)
if [ -z "$pid" ]; then echo "the app did not start"; cat "$tmp/idle.log"; exit 1; fi
tick=$(getconf CLK_TCK)
cpu() { awk '{print $14 + $15}' "/proc/$1/stat"; }
a=$(cpu "$pid"); sleep 10; b=$(cpu "$pid")
echo "CPU over 10 s idle: $(( (b - a) * 1000 / tick )) ms ($(awk -v d=$((b - a)) -v t="$tick" 'BEGIN{printf "%.2f", 100*d/t/10}') % of one core)"
kill "$pid" 2>/dev/null || true
wait 2>/dev/null || true

echo "== UI-thread time per frame while a 512×512 region solves"
target/release/examples/noise_image "$tmp/noise.png" 512
xvfb-run -a -s "-screen 0 1600x1000x24" target/release/metamer "$tmp/noise.png" \
  --region 0,0,512,512 --screenshot "$tmp/region.png" --frame-stats 2>&1 | grep 'UI-thread' || true
