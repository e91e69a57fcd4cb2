#!/usr/bin/env bash
# The point method's timed CLI benchmark (issue: read to write, normals computed, peak RSS per
# point, 1M and 4M points): `scanfit generate panel` with its normals and label stripped (a raw
# x y z scan), then `/usr/bin/time scanfit segment`; and the ARI of the full 1M file against its
# `label`. Usage: bench/segment_cli.sh [BUILD_DIR] [WORK_DIR]   (needs python3; about 2 minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build}/bin/scanfit
work=${2:-$(mktemp -d)}
mkdir -p "$work"

# A binary PLY's vertex properties: keep x y z (and, with "label", the int label).
strip() {
  python3 - "$@" <<'PY'
import struct, sys
src, dst, keep_label = sys.argv[1], sys.argv[2], sys.argv[3] == "label"
data = open(src, "rb").read()
end = data.index(b"end_header\n") + 11
lines = data[:end].decode().splitlines()
n = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
props = [l.split() for l in lines if l.startswith("property")]
size = {"float": 4, "int": 4, "uchar": 1}
offset, at = {}, 0
for p in props:
    offset[p[2]] = at
    at += size[p[1]]
out = bytearray(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                 "property float z\n%send_header\n" % (n, "property int label\n" if keep_label else "")).encode())
body = memoryview(data)[end:]
for i in range(n):
    r = body[i * at:(i + 1) * at]
    out += r[offset["x"]:offset["x"] + 12]
    if keep_label:
        out += r[offset["label"]:offset["label"] + 4]
open(dst, "wb").write(out)
PY
}

# ARI, purity and unassigned share of `region` against `label` in a binary PLY.
score() {
  python3 - "$1" <<'PY'
import struct, sys
from collections import Counter
from math import comb
data = open(sys.argv[1], "rb").read()
end = data.index(b"end_header\n") + 11
lines = data[:end].decode().splitlines()
n = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
size = {"float": 4, "int": 4, "uchar": 1}
offset, at = {}, 0
for p in (l.split() for l in lines if l.startswith("property")):
    offset[p[2]] = at
    at += size[p[1]]
body = data[end:]
pairs, labels, regions = Counter(), Counter(), Counter()
for i in range(n):
    label, = struct.unpack_from("<i", body, i * at + offset["label"])
    region, = struct.unpack_from("<i", body, i * at + offset["region"])
    pairs[label, region] += 1
    labels[label] += 1
    regions[region] += 1
both = sum(comb(v, 2) for v in pairs.values())
a, b = sum(comb(v, 2) for v in labels.values()), sum(comb(v, 2) for v in regions.values())
expected = a * b / comb(n, 2)
ari = (both - expected) / ((a + b) / 2 - expected)
kept = [r for r in regions if r >= 0]
purity = sum(max(v for (l, r), v in pairs.items() if r == k) for k in kept) / max(1, n - regions[-1])
print("ARI %.4f purity %.4f unassigned %.2f%% regions %d" % (ari, purity, 100.0 * regions[-1] / n, len(kept)))
PY
}

echo "load before: $(uptime)"
for points in 1000000 4000000; do
  "$bin" generate panel "$work/panel-$points.ply" --n "$points" > /dev/null
  strip "$work/panel-$points.ply" "$work/panel-$points-xyz.ply" xyz
  count=$(grep -a -m1 "element vertex" "$work/panel-$points-xyz.ply" | cut -d' ' -f3)
  for run in 1 2 3; do
    /usr/bin/time -f "%e %U %M" -o "$work/time" "$bin" segment "$work/panel-$points-xyz.ply" "$work/out.ply" \
      --method points > /dev/null 2>&1
    read -r wall user rss < "$work/time"
    echo "panel x y z, $count points, run $run: $wall s wall, $user s user, peak RSS $rss KB," \
      "$(python3 -c "print(round($rss * 1024 / $count, 1))") bytes/point"
  done
done
"$bin" segment "$work/panel-1000000.ply" "$work/out.ply" --method points > /dev/null 2>&1
echo "panel 1M with normals and label: $(score "$work/out.ply")"
echo "load after: $(uptime)"
