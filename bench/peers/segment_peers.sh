#!/usr/bin/env bash
# The point-segmentation peer table: every (input, method) in a process of its own, so that each
# row's peak RSS is that method's alone. Usage: segment_peers.sh [BUILD_DIR] [--quick]
#   BUILD_DIR: a build with -DSCANFIT_PEERS=ON (default build-peers beside this repository);
#   --quick: the 200k clouds and the ball only. The load average is printed before and after.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build-peers}
quick=${2:-}
bin=$build/bin/segment_peers
ball=$here/../shared/data/labeled/cgal_ball/ball.ply

# kind, points, and PCL's best k against the truth (of 24, 50, 100, 200; the ball's of 16, 24, 30,
# 50) when it is not the rule's 24 (bench/peers/README.md: how the settings were chosen).
inputs=("panel 200000 24" "primitives 200000 24")
[[ $quick == --quick ]] || inputs+=("panel 1000000 100" "primitives 1000000 100")

echo "load before: $(uptime)"
"$bin" --header
for spec in "${inputs[@]}"; do
  read -r kind points best_k <<<"$spec"
  methods=("scanfit" "pcl")
  [[ $best_k == 24 ]] || methods+=("pcl --k $best_k")
  methods+=("pcl --tutorial")
  for method in "${methods[@]}"; do
    # shellcheck disable=SC2086  # method carries its flags
    "$bin" --method $method --input "$kind" --points "$points" --noise 0.05
  done
done
if [[ -f $ball ]]; then
  for method in "scanfit" "pcl" "pcl --k 16" "pcl --tutorial"; do
    # shellcheck disable=SC2086
    "$bin" --method $method --input "$ball" --label segment_index
  done
fi
echo "load after: $(uptime)"
