#!/usr/bin/env bash
# Issue 18's benchmark: stitch and export of the segmented 1M-point panel, each a timed CLI run
# (read to write; wall, CPU and peak RSS per point from /usr/bin/time), and their sum against the
# goal of 5 s; the continuity before and after per pair, and the CAD model's report.
# Usage: bench/stitch_export_cli.sh [BUILD_DIR] [WORK_DIR] [POINTS]   (about a minute)
set -euo pipefail
source "$(dirname "$0")/cli_common.sh"

"$bin" generate panel "$work/panel.ply" --n "$points" -q
"$bin" segment "$work/panel.ply" "$work/seg.ply" --surfaces "$work/surfaces.json" -q

timed() {  # name, command...: prints wall s, CPU s and peak RSS bytes per point
  local name=$1
  shift
  /usr/bin/time -f "%e %U %S %M" -o "$work/$name.time" "$@"
  read -r wall user sys kb < "$work/$name.time"
  python3 -c "import sys; w,u,s,kb,n=map(float,sys.argv[1:]); print(f'$name: {w:.2f} s wall, {u+s:.2f} s CPU, peak {kb/1024:.0f} MB ({kb*1024/n:.0f} B/pt)')" \
    "$wall" "$user" "$sys" "$kb" "$points"
}
timed stitch "$bin" stitch "$work/seg.ply" "$work/surfaces.json" "$work/stitched.ply" "$work/stitched.json" \
  --report "$work/stitch.json" -q
timed export "$bin" export "$work/stitched.json" "$work/model.step" --scan "$work/stitched.ply" \
  --report "$work/export.json" -q
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
wall = [float(open(f"{work}/{n}.time").read().split()[0]) for n in ("stitch", "export")]
print(f"stitch + export: {sum(wall):.2f} s (goal 5 s)")
for p in json.load(open(f"{work}/stitch.json"))["pairs"]:
    print(f"pair {p['a']}-{p['b']}: gap {p['gap_before']:.4f} -> {p['gap_after']:.4f} mm, "
          f"mean angle {p['angle_before'] * 57.29578:.2f} -> {p['angle_after'] * 57.29578:.2f} deg")
e = json.load(open(f"{work}/export.json"))
print({k: e[k] for k in ("faces", "shared_edges", "free_edges", "max_seam_gap", "tolerance", "valid")})
PY
