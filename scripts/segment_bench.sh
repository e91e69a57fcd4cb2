#!/bin/sh
# Timed CLI run of `scanfit segment` on the generated panel (noise 0.05 mm): wall time, peak RSS
# and bytes per point from the report (getrusage/VmHWM of the whole process: reading, normals,
# growth and writing included). Usage: scripts/segment_bench.sh [BUILD_DIR] [POINTS...]
set -eu
build=${1:-build}
[ $# -gt 0 ] && shift
points=${*:-1000000 4000000}
bin=$build/bin/scanfit
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in $points; do
  "$bin" generate panel "$work/panel.ply" --n "$n" --noise 0.05 -q
  "$bin" segment "$work/panel.ply" "$work/out.ply" --report "$work/report.json" -q
  python3 - "$work/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
n = r["input"]["points"]
print(f'{n} points: {r["seconds"]:.2f} s (features {r["seconds_features"]:.2f} s, growth {r["seconds_growth"]:.2f} s), '
      f'peak RSS {r["peak_rss_bytes"] / 1e6:.0f} MB = {r["peak_rss_bytes"] / n:.0f} bytes/point, '
      f'{r["regions"]} regions, {r["unassigned"]} unassigned')
PY
done
