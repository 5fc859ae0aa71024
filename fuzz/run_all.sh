#!/usr/bin/env sh
# Runs the fuzz targets (all eight, or those named) for RUNS executions each (default 1 000 000)
# from the seed corpora, one after the other, and prints the count of each from libFuzzer's final
# statistics. Needs nightly and cargo-fuzz (`cargo install cargo-fuzz`); the session target builds
# the explorer too (`--features session`). A crash, panic, leak, time-out (10 s) or memory blow-up
# stops the run with the target's log (in fuzz/logs/) and exit status 1.
set -eu
cd "$(dirname "$0")"
RUNS=${RUNS:-1000000}
# MAX_TIME (seconds) caps each target's run; the count reached is printed either way.
LIMIT=""
[ -n "${MAX_TIME:-}" ] && LIMIT="-max_total_time=$MAX_TIME"
TARGETS=${*:-curves_csv rgb_file rgb_npy image session spectral_envi spectral_exr band_folder}
sh make_corpora.sh
mkdir -p logs
for t in $TARGETS; do
    features=""
    [ "$t" = session ] && features="--features session"
    # Inputs up to 64 KiB (the largest shipped CSV is 62 KB); images up to 16 KiB, which covers
    # every seed and keeps the decoders' executions fast. -rss_limit_mb: the image decoders may
    # allocate up to the image crate's 512 MiB limit.
    max_len=65536
    [ "$t" = image ] && max_len=16384
    [ "$t" = spectral_exr ] && max_len=65536
    [ "$t" = band_folder ] && max_len=16384
    if ! cargo +nightly fuzz run -O $features "$t" "corpus/$t" -- \
        -runs="$RUNS" $LIMIT -max_len="$max_len" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
        > "logs/$t.log" 2>&1; then
        echo "$t: FAILED (fuzz/logs/$t.log)"
        tail -30 "logs/$t.log"
        exit 1
    fi
    runs=$(grep -E '^stat::number_of_executed_units' "logs/$t.log" | awk '{print $2}')
    echo "$t: $runs executions, no crash, panic or hang"
done
