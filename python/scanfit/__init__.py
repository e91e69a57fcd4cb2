"""scanfit: noisy 3D scans to fair, tolerance-bounded surfaces.

The C++ library's stages for numpy, with keyword arguments named as the command-line flags
(`scanfit smooth --width 3x` is `scanfit.smooth(scan, width="3x")`) and results that carry the
keys of the command's report as attributes, with the arrays it computed:

    read, write, generate            scans in and out (Scan: points, normals, faces, attributes)
    smooth, analyze, segment, fit    the stages of `scanfit pipeline`, in its order
    stitch, reconstruct, export      C0 stitching, the reconstructed mesh, the STEP/IGES model
    render                           pictures as arrays or PNGs
    distance_to_truth, normal_angle_error, adjusted_rand_index, purity   scores against truth
    to_open3d, from_open3d           Open3D's PointCloud / TriangleMesh, where open3d is installed

Points are used in place when they are (N, 3) float32 in C order; see help(scanfit.Scan).
Errors: scanfit.Error (a RuntimeError) and under it InputError and TopologyError (also ValueError)
and FitError, with the library's message.
"""

from ._scanfit import (
    Error,
    FitError,
    InputError,
    Result,
    Scan,
    TopologyError,
    adjusted_rand_index,
    analyze,
    debug_positions_address,
    distance_to_truth,
    export,
    fit,
    generate,
    normal_angle_error,
    purity,
    read,
    reconstruct,
    render,
    segment,
    smooth,
    stitch,
    write,
)
from ._open3d import from_open3d, to_open3d

__all__ = [
    "Error", "FitError", "InputError", "Result", "Scan", "TopologyError",
    "adjusted_rand_index", "analyze", "debug_positions_address", "distance_to_truth", "export", "fit",
    "from_open3d", "generate", "normal_angle_error", "purity", "read", "reconstruct", "render",
    "segment", "smooth", "stitch", "to_open3d", "write",
]
