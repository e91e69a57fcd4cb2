# Sourced by the timed CLI benchmarks with their arguments: [BUILD_DIR] [WORK_DIR] [POINTS].
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${1:-$here/build}/bin/scanfit
work=${2:-$(mktemp -d)}
points=${3:-1000000}
mkdir -p "$work"
