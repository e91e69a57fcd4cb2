"""Conversion to and from Open3D's geometry, where the `open3d` package is installed.

Open3D holds points as float64 and faces as int32, so each direction copies once: to_open3d into
Open3D's vectors, from_open3d from their float64 view into a float32 Scan.
"""

import numpy as np

from ._scanfit import Scan


def _open3d():
    try:
        import open3d
    except ImportError as e:
        raise ImportError("scanfit: this needs the open3d package (Debian: python3-open3d)") from e
    return open3d


def to_open3d(scan):
    """to_open3d(scan) -> open3d.geometry.PointCloud or TriangleMesh

    A TriangleMesh when the scan has faces (vertices, triangles and vertex normals), else a
    PointCloud (points and normals). Colours come along when the scan has uchar red, green, blue
    attributes. Attributes other than those have no place in Open3D's geometry and are left out.
    """
    o3d = _open3d()
    points = o3d.utility.Vector3dVector(np.asarray(scan.points, dtype=np.float64))
    normals = None if scan.normals is None else o3d.utility.Vector3dVector(np.asarray(scan.normals, dtype=np.float64))
    colours = None
    if all(name in scan.attributes for name in ("red", "green", "blue")):
        rgb = np.stack([scan.attributes[name] for name in ("red", "green", "blue")], axis=1)
        colours = o3d.utility.Vector3dVector(rgb.astype(np.float64) / 255.0)
    if scan.is_mesh:
        geometry = o3d.geometry.TriangleMesh(points, o3d.utility.Vector3iVector(np.asarray(scan.faces, dtype=np.int32)))
        if normals is not None:
            geometry.vertex_normals = normals
        if colours is not None:
            geometry.vertex_colors = colours
        return geometry
    geometry = o3d.geometry.PointCloud(points)
    if normals is not None:
        geometry.normals = normals
    if colours is not None:
        geometry.colors = colours
    return geometry


def from_open3d(geometry):
    """from_open3d(geometry) -> Scan

    A Scan of an Open3D PointCloud (points, normals) or TriangleMesh (vertices, triangles, vertex
    normals), with red, green, blue (uchar) attributes where it has colours. The points are
    converted from Open3D's float64 to float32 once.
    """
    o3d = _open3d()
    if isinstance(geometry, o3d.geometry.TriangleMesh):
        points, faces = np.asarray(geometry.vertices), np.asarray(geometry.triangles)
        normals = np.asarray(geometry.vertex_normals) if geometry.has_vertex_normals() else None
        colours = np.asarray(geometry.vertex_colors) if geometry.has_vertex_colors() else None
    elif isinstance(geometry, o3d.geometry.PointCloud):
        points, faces = np.asarray(geometry.points), None
        normals = np.asarray(geometry.normals) if geometry.has_normals() else None
        colours = np.asarray(geometry.colors) if geometry.has_colors() else None
    else:
        raise TypeError(f"from_open3d: expected a PointCloud or TriangleMesh, got {type(geometry).__name__}")
    attributes = {}
    if colours is not None:
        rgb = np.clip(np.rint(colours * 255.0), 0, 255).astype(np.uint8)
        attributes = {"red": rgb[:, 0].copy(), "green": rgb[:, 1].copy(), "blue": rgb[:, 2].copy()}
    return Scan(points, normals=normals, faces=faces, attributes=attributes)
