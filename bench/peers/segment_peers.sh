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

inputs=("panel 200000" "primitives 200000")
[[ $quick == --quick ]] || inputs+=("panel 1000000" "primitives 1000000")

echo "load before: $(uptime)"
"$bin" --header
for spec in "${inputs[@]}"; do
  read -r kind points <<<"$spec"
  for method in "scanfit" "pcl" "pcl --tutorial"; do
    # shellcheck disable=SC2086  # method carries its flags
    "$bin" --method $method --input "$kind" --points "$points" --noise 0.05
  done
done
if [[ -f $ball ]]; then
  for method in "scanfit" "pcl" "pcl --tutorial"; do
    # shellcheck disable=SC2086
    "$bin" --method $method --input "$ball" --label segment_index
  done
fi
echo "load after: $(uptime)"
