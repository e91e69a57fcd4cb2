#!/usr/bin/env bash
# Exact duplicates cost (issue: 1M points with 10% exact duplicates within 1.2x of the time without
# them): `scanfit generate panel` of 1M points, the same file with copies of random points appended
# until a tenth of the points are copies, then `/usr/bin/time scanfit smooth|analyze|segment` of
# each: points, seconds (read to write), peak RSS.
# Usage: bench/duplicates_cli.sh [BUILD_DIR] [WORK_DIR] [POINTS]   (needs python3; about 3 minutes)
set -euo pipefail
source "$(dirname "$0")/cli_common.sh"

"$bin" generate panel "$work/distinct.ply" --n "$points" -q
# Appends raw copies of seeded random records of a binary PLY (fixed-size vertex records, no faces).
python3 - "$work/distinct.ply" "$work/duplicates.ply" <<'PY'
import random, sys
data = open(sys.argv[1], "rb").read()
end = data.index(b"end_header\n") + 11
header = data[:end].decode()
n = int(next(l for l in header.splitlines() if l.startswith("element vertex")).split()[2])
record = (len(data) - end) // n
copies = n // 9  # a tenth of n + n // 9 points are copies
rng = random.Random(1)
body = bytearray(data[end:])
for _ in range(copies):
    i = rng.randrange(n)
    body += data[end + i * record:end + (i + 1) * record]
header = header.replace("element vertex %d\n" % n, "element vertex %d\n" % (n + copies))
open(sys.argv[2], "wb").write(header.encode() + bytes(body))
PY

printf '%-8s %-11s %9s %10s %8s %12s\n' command input points duplicates seconds peak_rss_MB
for command in smooth analyze segment; do
  for input in distinct duplicates; do
    /usr/bin/time -f '%e %M' -o "$work/time.txt" "$bin" "$command" "$work/$input.ply" "$work/out.ply" \
      --report "$work/report.json" -q
    read -r seconds kilobytes < "$work/time.txt"
    python3 - "$work/report.json" "$command" "$input" "$seconds" "$kilobytes" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print("%-8s %-11s %9d %10d %8s %12.1f" % (sys.argv[2], sys.argv[3], r["input"]["points"], r.get("duplicate_points", 0),
                                          sys.argv[4], int(sys.argv[5]) / 1024))
PY
  done
done
