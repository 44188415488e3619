#!/usr/bin/env bash
# Where the path tracer's JIT-compiled kernel spends its time on lavapipe (a benchmark script,
# not a test). perf sees llvmpipe's kernel only as addresses in anonymous memory, so this
# samples a running render with perf, copies the sampled address range out of the process with
# gdb, disassembles it with objdump and prints the hottest instructions with their samples
# (the full annotated listing is left in OUT/annotated.s). Read it next to
# `GALLIVM_DEBUG=asm specula render …` (llvmpipe's own listing of the same code, offsets from
# the function start) and Mesa's gallivm/lp_bld_nir_soa.c (docs/PERFORMANCE-render.md,
# session 9, reads a divergent storage load this way).
#
#   bench/jit_profile.sh SPECULA [SCENE] [OUT]
set -euo pipefail
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg-$(id -u)}
mkdir -p "$XDG_RUNTIME_DIR" && chmod 0700 "$XDG_RUNTIME_DIR"
bin=$1
scene=${2:-assets/cornell.gltf}
out=${3:-$(mktemp -d)}
mkdir -p "$out"
"$bin" render "$scene" --spp 4096 --width 128 --height 128 --out "$out/img.exr" > "$out/render.log" 2>&1 &
render=$!
trap 'kill $render 2>/dev/null || true' EXIT
sleep 4
perf record -q -o "$out/perf.data" -F 4000 -p "$render" -- sleep 4 > /dev/null 2>&1
perf script -i "$out/perf.data" -F ip,dso 2>/dev/null | awk '/perf-[0-9]+\.map|\[unknown\]/ { print $1 }' | sort > "$out/ips"
lo=$(head -1 "$out/ips")
hi=$(tail -1 "$out/ips")
# The executable mappings holding the lowest and the highest sampled address.
read -r base end < <(python3 - "$render" "$lo" "$hi" <<'PY'
import sys
lo, hi = int(sys.argv[2], 16), int(sys.argv[3], 16)
s = e = 0
for line in open(f"/proc/{sys.argv[1]}/maps"):
    a, b = (int(x, 16) for x in line.split()[0].split("-"))
    if "x" in line.split()[1]:
        s = a if a <= lo < b else s
        e = b if a <= hi < b else e
print(s, e)
PY
)
gdb -p "$render" -batch -ex "dump binary memory $out/jit.bin $base $end" > "$out/gdb.log" 2>&1
kill "$render" 2>/dev/null || true
objdump -D -b binary -m i386:x86-64 --adjust-vma="$base" "$out/jit.bin" > "$out/jit.s"
python3 - "$out" <<'PY'
import collections, re, sys
out = sys.argv[1]
hits = collections.Counter(int(l, 16) for l in open(f"{out}/ips") if l.strip())
total = sum(hits.values())
lines = []
for l in open(f"{out}/jit.s"):
    m = re.match(r"\s*([0-9a-f]+):", l)
    lines.append((hits.get(int(m.group(1), 16), 0) if m else 0, l.rstrip()))
with open(f"{out}/annotated.s", "w") as f:
    for c, l in lines:
        f.write(f"{c:6d} {l}\n")
print(f"{total} samples in the kernel; hottest instructions (OUT/annotated.s has all):")
for c, l in sorted(lines, key=lambda x: -x[0])[:25]:
    print(f"{c:6d} {100 * c / max(total, 1):5.1f}%  {l.strip()[:100]}")
PY
echo "listing: $out/annotated.s"
