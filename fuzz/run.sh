#!/bin/sh
# Runs one fuzz target (or all) for RUNS executions, seeded from the examples:
#   fuzz/run.sh robot_file 1000000
#   fuzz/run.sh all 1000000
# The working corpus grows in fuzz/corpus/TARGET (not committed); crashes land in
# fuzz/artifacts/TARGET — copy each into fuzz/regressions/TARGET/ with a test.
set -e
cd "$(dirname "$0")"
runs=${2:-1000000}
examples() {
    case "$1" in
        robot_file) echo ../examples/robots ;;
        scenario_file) echo ../examples/scenarios ;;
        sources_file) echo ../examples/sources ;;
        design_file) echo ../examples/mechanism/design.toml ;;
        mrm_params_file) echo ../examples/mechanism/mrm.toml ;;
        fit_csv) echo ../examples/data ;;
        current_profile) echo ../examples/mechanism/heat_profile.csv ;;
    esac
}
one() {
    mkdir -p "corpus/$1" "regressions/$1" "seeds/$1"
    # Single files of examples/ are copied into the working corpus (libFuzzer reads folders).
    for e in $(examples "$1"); do
        if [ -f "$e" ]; then cp "$e" "corpus/$1/"; else cp "$e"/* "corpus/$1/"; fi
    done
    # No sanitizer (the loaders are safe Rust; libFuzzer still catches panics, stack overflows,
    # timeouts and memory), debug assertions on (overflow checks).
    cargo +nightly fuzz run --sanitizer none --debug-assertions "$1" "corpus/$1" "seeds/$1" "regressions/$1" -- \
        -runs="$runs" -max_len=8192 -timeout=10 -rss_limit_mb=2048 -dict=toml.dict -print_final_stats=1
}
if [ "$1" = all ]; then
    for t in robot_file scenario_file sources_file design_file mrm_params_file fit_csv current_profile; do one "$t"; done
else
    one "$1"
fi
