#!/usr/bin/env bash
# Instructions executed by the path tracer's JIT-compiled kernel on lavapipe (a benchmark
# script, not a test): callgrind counts every instruction of the process, and the code
# llvmpipe compiles for the kernel appears as functions without a symbol ("[???]"), which this
# sums. Unlike wall time it does not move with the load of a shared machine, so it separates
# kernel changes of a few per cent (docs/PERFORMANCE-render.md, session 9).
#
#   bench/kernel_ir.sh SPECULA [SCENE] [extra render options]
#
# Valgrind reports a CPU without AVX-512, so the first run compiles the kernel again (about
# 3 minutes under valgrind) into Mesa's shader cache; the script renders twice and counts the
# second run. Default: assets/cornell.gltf, 32 × 32, 8 spp.
set -euo pipefail
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg-$(id -u)}
mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
bin=$1
scene=${2:-assets/cornell.gltf}
shift $(( $# < 2 ? $# : 2 ))
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for run in 1 2; do
  valgrind --tool=callgrind --smc-check=all --callgrind-out-file="$out/cg.out" \
    "$bin" render "$scene" --spp 8 --width 32 --height 32 --out "$out/img.exr" "$@" \
    > "$out/log" 2>&1
done
grep -E "spp, " "$out/log" | tail -1
callgrind_annotate "$out/cg.out" 2>/dev/null | grep '\[???\]' |
  awk '{ x = $1; gsub(",", "", x); s += x } END { printf "kernel instructions: %d\n", s }'
