#!/usr/bin/env sh
# Runs every fuzz target for RUNS executions (default 1 000 000) from the seed corpora, one after
# the other, and prints libFuzzer's last status line of each. Needs nightly and cargo-fuzz
# (`cargo install cargo-fuzz`). The session target builds the explorer too (`--features session`).
set -eu
cd "$(dirname "$0")"
RUNS=${RUNS:-1000000}
sh make_corpora.sh
for t in curves_csv rgb_file image session; do
    features=""
    [ "$t" = session ] && features="--features session"
    # -rss_limit_mb: the image decoders may allocate up to the image crate's 512 MiB limit.
    cargo +nightly fuzz run -O $features "$t" "corpus/$t" -- \
        -runs="$RUNS" -max_len=65536 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
        > "logs/$t.log" 2>&1 || { echo "$t: FAILED (fuzz/logs/$t.log)"; tail -30 "logs/$t.log"; exit 1; }
    echo "$t: $(grep -E '^stat::number_of_executed_units' "logs/$t.log" | awk '{print $2}') executions, 0 crashes ($(grep -E 'Done [0-9]+ runs' "logs/$t.log" | tail -1))"
done
