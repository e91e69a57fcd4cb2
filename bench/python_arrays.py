"""What handing 1M points to scanfit costs from Python, beside Open3D's conversion of the same array:
time (best of 7) and peak memory added (each in a process of its own).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_arrays.py

scanfit.debug_positions_address() takes the points exactly as every stage does (the Shape the
library reads, its finite check included) and returns the address the library sees.
"""

import subprocess
import sys

CASES = {
    "scanfit: float32 points, in place": "scanfit.debug_positions_address(points32)",
    "scanfit: float64 points, converted once": "scanfit.debug_positions_address(points64)",
    "open3d: Vector3dVector(float64)": "open3d.utility.Vector3dVector(points64)",
    "open3d: PointCloud(Vector3dVector(float64))": "open3d.geometry.PointCloud(open3d.utility.Vector3dVector(points64))",
    "open3d: Vector3dVector(float32)": "open3d.utility.Vector3dVector(points32)",
}

MEASURE = """
import resource, time
import numpy as np
import scanfit
try:
    import open3d
except ImportError:
    open3d = None
points32 = np.random.default_rng(1).random((1_000_000, 3), dtype=np.float32)
points64 = points32.astype(np.float64)
if "open3d" in {statement!r} and open3d is None:
    print("-")
    raise SystemExit
assert scanfit.debug_positions_address(points32) == points32.ctypes.data
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
kept = {statement}
added = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
times = []
for _ in range(7):
    start = time.perf_counter()
    {statement}
    times.append(time.perf_counter() - start)
print(f"{{1000 * min(times):9.2f}} ms {{added / 1024:7.1f}} MB")
"""

for name, statement in CASES.items():
    result = subprocess.run([sys.executable, "-c", MEASURE.format(statement=statement)], capture_output=True, text=True,
                            check=True)
    print(f"{name:46s} {result.stdout.strip()}")
