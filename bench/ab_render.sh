#!/usr/bin/env bash
# Before/after check of the path tracer (a benchmark script, not a test): renders the bundled
# scenes with two `specula` binaries, same seed and spp, and compares the EXR bytes; then times
# a cold render (pipeline compile included, Mesa's shader cache off) of each, interleaved.
# The identity renders are 96×72 (the compile dominates their time).
#
#   bench/ab_render.sh OLD_SPECULA NEW_SPECULA [RUNS]
#
# Prints "identical" or "DIFFERENT" per scene and option set, then the wall time of
# `render --spp 4` and the Msamples/s the binary reports, per run.
set -euo pipefail
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg-$(id -u)}
mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
old=$1
new=$2
runs=${3:-2}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
size="--width 96 --height 72"
status=0
for scene in assets/showcase.gltf assets/furnace.gltf; do
    for opts in "" "--no-nee"; do
        name=$(basename "$scene" .gltf)
        # shellcheck disable=SC2086
        "$old" render "$scene" $size --spp 4 --seed 7 $opts --out "$out/old.exr" >/dev/null
        # shellcheck disable=SC2086
        "$new" render "$scene" $size --spp 4 --seed 7 $opts --out "$out/new.exr" >/dev/null
        if cmp -s "$out/old.exr" "$out/new.exr"; then
            echo "$name ${opts:-(default)}: identical"
        else
            echo "$name ${opts:-(default)}: DIFFERENT"
            status=1
        fi
    done
done
export MESA_SHADER_CACHE_DISABLE=true
for run in $(seq "$runs"); do
    for which in old new; do
        bin=$old
        [ "$which" = new ] && bin=$new
        t0=$(date +%s.%N)
        line=$("$bin" render --spp 4 --out "$out/t.exr" | tail -1)
        t1=$(date +%s.%N)
        printf '%s run %d: %.2f s wall (cold, compile included); %s\n' "$which" "$run" \
            "$(echo "$t1 - $t0" | bc)" "$(echo "$line" | grep -o '[0-9.]* Msamples/s')"
    done
done
exit $status
