#!/usr/bin/env bash
# The reconstruction peer table: Open3D's screened Poisson (depth 10) and `scanfit reconstruct`
# (without and with --surfaces), on the 1M-point panel (noise 0.05 mm), each under /usr/bin/time -v (wall
# time and peak RSS of the whole process, reading and writing included), each mesh scored by
# reconstruct_score against the panel's truth. Usage: reconstruct_peers.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR: a build with the benchmarks (default build beside this repository; it needs the
#   targets scanfit_cli and reconstruct_score); OUT_DIR: where the scan, truth, meshes, logs and
#   scores go (default out/reconstruct_peers). Installs Debian's python3-open3d when it is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}
out=${2:-$here/out/reconstruct_peers}
scanfit=$build/bin/scanfit
score=$build/bin/reconstruct_score
mkdir -p "$out"

# Debian's Open3D is a module of Debian's python3, not of whatever python3 comes first on PATH.
python=/usr/bin/python3
if ! dpkg-query -W -f='${Status}' python3-open3d 2>/dev/null | grep -q "install ok installed"; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends python3-open3d >/dev/null
fi

scan=$out/panel.ply
truth=$out/panel-truth.ply
[[ -f $scan && -f $truth ]] || "$scanfit" generate panel "$scan" --n 1000000 --noise 0.05 --truth "$truth" --quiet

# timed NAME COMMAND...: runs COMMAND under /usr/bin/time -v, its log in OUT/NAME.time.
timed() {
  local name=$1
  shift
  /usr/bin/time -v -o "$out/$name.time" "$@"
  awk -F': ' '/Elapsed \(wall clock\)/ { wall = $2 } /Percent of CPU/ { cpu = $2 } /Maximum resident set size/ { rss = $2 }
    END { printf "%s: wall %s, CPU %s, peak RSS %.2f GB\n", "'"$name"'", wall, cpu, rss / 1048576 }' "$out/$name.time"
}

# Open3D with the scan's own normals (the true ones, as `generate` writes them), and with its own
# estimate (30 nearest points, each turned to the side of the true normal, so that the orientation
# is not what is measured); all threads.
read -r -d '' poisson <<'PY' || true
import sys, time
import numpy as np
import open3d as o3d
cloud = o3d.io.read_point_cloud(sys.argv[1])
start = time.perf_counter()
if sys.argv[3] == "estimated":
    true_normals = np.asarray(cloud.normals).copy()
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
    estimated = np.asarray(cloud.normals)
    estimated[np.einsum("ij,ij->i", estimated, true_normals) < 0] *= -1
    cloud.normals = o3d.utility.Vector3dVector(estimated)
mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(cloud, depth=10)
print(f"{sys.argv[3]} normals: {len(cloud.points)} points -> {len(mesh.vertices)} vertices, "
      f"{len(mesh.triangles)} triangles in {time.perf_counter() - start:.1f} s (normals and Poisson)", file=sys.stderr)
o3d.io.write_triangle_mesh(sys.argv[2], mesh, write_vertex_colors=False)
PY

echo "load before: $(uptime)"
for normals in file estimated; do
  name=open3d_poisson_$normals
  timed "$name" "$python" -c "$poisson" "$scan" "$out/$name.ply" "$normals"
  "$score" --truth "$truth" --scan "$scan" --mesh "$out/$name.ply" | tee "$out/$name.json"
done

# scanfit from the points (the file's normals, as Open3D had them), and with the surfaces of its own
# segmentation (the segment run is not in the timing).
timed scanfit_reconstruct "$scanfit" reconstruct "$scan" "$out/scanfit_reconstruct.ply" --quiet --report "$out/scanfit_reconstruct.report.json"
"$score" --truth "$truth" --scan "$scan" --mesh "$out/scanfit_reconstruct.ply" | tee "$out/scanfit_reconstruct.json"
"$scanfit" segment "$scan" "$out/segmented.ply" --surfaces "$out/surfaces.json" --quiet
timed scanfit_reconstruct_surfaces "$scanfit" reconstruct "$out/segmented.ply" "$out/scanfit_reconstruct_surfaces.ply" \
  --surfaces "$out/surfaces.json" --quiet --report "$out/scanfit_reconstruct_surfaces.report.json"
"$score" --truth "$truth" --scan "$scan" --mesh "$out/scanfit_reconstruct_surfaces.ply" | tee "$out/scanfit_reconstruct_surfaces.json"
echo "load after: $(uptime)"
