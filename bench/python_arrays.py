"""What handing 1M points to scanfit costs from Python, beside Open3D's conversion of the same array.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_arrays.py

scanfit.debug_positions_address() takes the points exactly as every stage does (the Shape the
library reads, its finite check included) and returns the address the library sees.
"""

import time

import numpy as np

import scanfit

N = 1_000_000


def best_of(function, runs=7):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


points32 = np.random.default_rng(1).random((N, 3), dtype=np.float32)
points64 = points32.astype(np.float64)
assert scanfit.debug_positions_address(points32) == points32.ctypes.data
rows = [
    ("scanfit: float32 points in place", best_of(lambda: scanfit.debug_positions_address(points32))),
    ("scanfit: float64 points, converted once", best_of(lambda: scanfit.debug_positions_address(points64))),
]
try:
    import open3d as o3d

    rows += [
        ("open3d: Vector3dVector(float64)", best_of(lambda: o3d.utility.Vector3dVector(points64))),
        ("open3d: Vector3dVector(float32)", best_of(lambda: o3d.utility.Vector3dVector(points32))),
    ]
except ImportError:
    print("open3d not installed: scanfit's figures only")
for name, seconds in rows:
    print(f"{name:45s} {1000 * seconds:8.2f} ms")
