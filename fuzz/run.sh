#!/usr/bin/env bash
# Coverage-guided fuzzing with AFL++ (cargo-afl, stable toolchain): builds the instrumented
# targets of fuzz/src/bin and runs each for SECONDS (default 60) from the seeds in fuzz/seeds/.
# A crash (a panic: the profile aborts) fails the run and is copied to fuzz/crashes/<target>/;
# turn it into a corpus file of the loader's tests (crates/scene/tests/data/bad or the material
# fuzz test; an eval_line crash a line of crates/brdf/src/eval_line.rs's tests) with the fix.
# Needs `cargo install cargo-afl --locked` (it builds AFL++ itself).
# Usage: bash fuzz/run.sh [SECONDS] [TARGET...]   (targets: material eval_line scene exr hdr)
set -euo pipefail
cd "$(dirname "$0")"
secs="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(material eval_line scene exr hdr)
# Non-interactive AFL++: no UI, no CPU-governor or core-pattern checks (CI containers cannot
# change them; both only affect speed or crash triage, not what is found).
export AFL_NO_UI=1 AFL_SKIP_CPUFREQ=1 AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_AFFINITY=1
export AFL_QUIET=1
cargo afl build --release --quiet 2>&1 | grep -v '^warning: .*profile' || true
test -x target/release/material
status=0
for t in "${targets[@]}"; do
    dict=()
    case "$t" in
        material) dict=(-x dict/material.dict) ;;
        eval_line) dict=(-x dict/material.dict -x dict/eval_line.dict) ;;
        scene) dict=(-x dict/gltf.dict) ;;
    esac
    rm -rf "out/$t" && mkdir -p out
    cargo afl fuzz -V "$secs" -i "seeds/$t" -o "out/$t" "${dict[@]}" "target/release/$t" \
        > "out-$t.log" 2>&1 || { echo "fuzz/$t: afl-fuzz failed (fuzz/out-$t.log):"; tail -20 "out-$t.log"; status=1; continue; }
    execs=$(awk -F: '/^execs_done/ {gsub(/ /, "", $2); print $2}' "out/$t/default/fuzzer_stats")
    paths=$(awk -F: '/^corpus_count/ {gsub(/ /, "", $2); print $2}' "out/$t/default/fuzzer_stats")
    crashes=$(find "out/$t/default/crashes" -type f -name 'id:*' | wc -l)
    echo "fuzz/$t: ${secs} s, ${execs} executions, ${paths} corpus entries, ${crashes} crashes"
    if [ "$crashes" -gt 0 ]; then
        mkdir -p "crashes/$t"
        cp "out/$t/default/crashes/"id:* "crashes/$t/"
        echo "fuzz/$t: crashing inputs copied to fuzz/crashes/$t/"
        status=1
    fi
done
exit $status
