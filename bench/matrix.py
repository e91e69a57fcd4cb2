#!/usr/bin/env python3
"""The speed matrix: every stage, as `scanfit` runs it from the command line, on 1M-point scans of
many kinds, so that the figure we quote is the worst row's and not our own generator's best.

Rows: the panel (one part), the scene (the panel and three machined blocks with 90-degree edges)
and the building (metres, a quarter of it foliage) in scanner order and shuffled, striped, uniform random and grid sampling, a mesh and a cloud, mm and
metres, and the real scans of ../shared/data tiled up to the size (a row says how). Each stage runs
in its own process under /usr/bin/time: wall, CPU (user + system) and peak RSS per point.
--threads-check runs each stage again on one thread and compares the outputs byte for byte.

    make python    # the module is used to tile and rescale the inputs
    PYTHONPATH=build/python /usr/bin/python3 bench/matrix.py [--n 1000000] [--rows panel,scene-uniform]
        [--stages smooth,analyze,segment,stitch] [--threads-check] [--work /tmp/scanfit-matrix]

Prints a Markdown table (README, "Speed on any scan") and writes the figures to WORK/matrix.json.
"""

import argparse
import filecmp
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scanfit

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT.parent / "shared" / "data"
STAGES = ["smooth", "analyze", "segment", "stitch", "reconstruct"]


def generated(kind, *flags):
    """A row made by `scanfit generate KIND --n N FLAGS`."""
    return ("generate", kind, list(flags))


def tiled(path, how):
    """A row made by tiling a real scan (see tile())."""
    return ("tile", path, how)


ROWS = {
    "panel": generated("panel"),
    "panel-shuffled": generated("panel", "--shuffle"),
    "panel-uniform-shuffled": generated("panel", "--sampling", "uniform", "--shuffle"),
    "panel-grid": generated("panel", "--sampling", "grid"),
    "panel-mesh": generated("panel", "--mesh"),
    "panel-mesh-shuffled": generated("panel", "--mesh", "--shuffle"),
    "scene-uniform": generated("scene", "--sampling", "uniform"),
    "scene-uniform-shuffled": generated("scene", "--sampling", "uniform", "--shuffle"),
    "scene-striped-shuffled": generated("scene", "--sampling", "striped", "--shuffle"),
    "scene-uniform-shuffled-metres": ("metres", "scene-uniform-shuffled", None),
    "building-shuffled": generated("building", "--shuffle"),
    "bunny-tiled": tiled(DATA / "real_scans/stanford_bunny/bun000.ply", "grid"),
    "table-scene-tiled": tiled(DATA / "real_scans/pcl/table_scene_mug_stereo_textured.pcd", "grid"),
}


def tile(source, n, out):
    """Copies of a real scan side by side on a square grid, each 1.2 of the scan's extent from the
    next, as many as reach n points; the copies keep the file's point order one after another."""
    scan = scanfit.read(str(source))
    points = np.asarray(scan.points, dtype=np.float64)
    points = points[np.isfinite(points).all(axis=1)]
    copies = max(1, math.ceil(n / len(points)))
    side = math.ceil(math.sqrt(copies))
    extent = points.max(axis=0) - points.min(axis=0)
    step = 1.2 * max(extent[0], extent[1])
    parts = [points + np.array([step * (c % side), step * (c // side), 0.0]) for c in range(copies)]
    scanfit.write(scanfit.Scan(np.concatenate(parts)[:n].astype(np.float32)), str(out))
    return f"{copies} copies of {source.name} ({len(points):,} points) on a {side} x {side} grid"


def to_metres(source, out):
    scan = scanfit.read(str(source))
    scanfit.write(scanfit.Scan(np.asarray(scan.points) * np.float32(0.001), faces=scan.faces), str(out))


def make_input(binary, name, n, work):
    recipe = ROWS[name]
    is_mesh = "--mesh" in recipe[2] if recipe[0] == "generate" else False
    out = work / f"{name}.ply"
    if recipe[0] == "generate":
        how = f"generate {recipe[1]} --n {n} {' '.join(recipe[2])}, x y z (and faces) only".strip()
        if not out.exists():
            subprocess.run([binary, "generate", recipe[1], str(out), "--n", str(n), *recipe[2], "-q"], check=True)
            # A scanner gives positions, not the true normals and labels the generator adds.
            scan = scanfit.read(str(out))
            scanfit.write(scanfit.Scan(scan.points, faces=scan.faces), str(out))
    elif recipe[0] == "metres":
        source = make_input(binary, recipe[1], n, work)[0]
        how = f"{recipe[1]} scaled by 0.001 (mm to m)"
        if not out.exists():
            to_metres(source, out)
    else:
        if not recipe[1].exists():
            return None, f"skipped: {recipe[1]} not found", False
        how = None
        if not out.exists():
            how = tile(recipe[1], n, out)
        how = how or f"{recipe[1].name} tiled on a grid up to {n:,} points"
    return out, how, is_mesh


def timed(command, threads=None):
    """Runs a scanfit command under /usr/bin/time: (wall s, cpu s, peak RSS bytes)."""
    extra = ["--threads", str(threads)] if threads else []
    start = time.monotonic()
    result = subprocess.run(["/usr/bin/time", "-f", "%U %S %M", *command, *extra, "-q"], capture_output=True, text=True)
    wall = time.monotonic() - start
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}: {result.stderr.strip()}")
    user, system, rss_kb = result.stderr.strip().splitlines()[-1].split()
    return wall, float(user) + float(system), int(rss_kb) * 1024


def stage_commands(binary, source, work, name, tag=""):
    base = work / f"{name}{tag}"
    return {
        "smooth": ([binary, "smooth", str(source), f"{base}-smooth.ply"], [f"{base}-smooth.ply"]),
        "analyze": ([binary, "analyze", str(source), f"{base}-analyzed.ply"], [f"{base}-analyzed.ply"]),
        "segment": ([binary, "segment", str(source), f"{base}-seg.ply", "--surfaces", f"{base}-surfaces.json"],
                    [f"{base}-seg.ply", f"{base}-surfaces.json"]),
        # stitch and reconstruct start from the segmentation of the two-thread run.
        "stitch": ([binary, "stitch", f"{work / name}-seg.ply", f"{work / name}-surfaces.json", f"{base}-stitched.ply",
                    f"{base}-stitched.json"], [f"{base}-stitched.ply", f"{base}-stitched.json"]),
        "reconstruct": ([binary, "reconstruct", str(source), f"{base}-reconstructed.ply"], [f"{base}-reconstructed.ply"]),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", default=str(ROOT / "build/bin/scanfit"))
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--rows", default=",".join(ROWS))
    parser.add_argument("--stages", default="smooth,analyze,segment,stitch")
    parser.add_argument("--threads-check", action="store_true")
    parser.add_argument("--work", default="/tmp/scanfit-matrix")
    args = parser.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    stages = [s for s in args.stages.split(",") if s]
    unknown = [s for s in stages if s not in STAGES] + [r for r in args.rows.split(",") if r not in ROWS]
    if unknown:
        sys.exit(f"matrix.py: unknown stage or row: {', '.join(unknown)}")

    rows = []
    for name in args.rows.split(","):
        source, how, is_mesh = make_input(args.bin, name, args.n, work)
        row = {"row": name, "input": how, "mesh": is_mesh, "stages": {}}
        rows.append(row)
        if source is None:
            print(f"{name}: {how}", file=sys.stderr)
            continue
        points = scanfit.read(str(source)).points.shape[0]
        row["points"] = points
        commands = stage_commands(args.bin, source, work, name)
        for stage in stages:
            command, outputs = commands[stage]
            wall, cpu, rss = timed(command)
            figures = {"wall": round(wall, 2), "cpu": round(cpu, 2), "rss_per_point": round(rss / points, 1)}
            if args.threads_check:
                one, one_outputs = stage_commands(args.bin, source, work, name, "-1thread")[stage]
                timed(one, threads=1)
                figures["threads_identical"] = all(filecmp.cmp(a, b, shallow=False) for a, b in zip(outputs, one_outputs))
            row["stages"][stage] = figures
            print(f"{name} {stage}: {figures}", file=sys.stderr)
    (work / "matrix.json").write_text(json.dumps(rows, indent=2) + "\n")

    header = "| row | points | " + " | ".join(f"{s} s (cpu), B/pt" for s in stages) + " |"
    print(header)
    print("|" + "---|" * (2 + len(stages)))
    for row in rows:
        if "points" not in row:
            continue
        cells = []
        for stage in stages:
            f = row["stages"][stage]
            same = "" if "threads_identical" not in f else (" =" if f["threads_identical"] else " DIFFERS")
            cells.append(f"{f['wall']:.1f} ({f['cpu']:.1f}), {f['rss_per_point']:.0f}{same}")
        print(f"| {row['row']} | {row['points']:,} | " + " | ".join(cells) + " |")
    for stage in stages:
        timed_rows = [r for r in rows if stage in r["stages"]]
        if timed_rows:
            worst = max(timed_rows, key=lambda r: r["stages"][stage]["wall"])
            print(f"\nworst {stage}: {worst['row']} {worst['stages'][stage]['wall']:.1f} s", end="")
    print()
    for row in rows:
        print(f"- {row['row']}: {row['input']}")


if __name__ == "__main__":
    main()
