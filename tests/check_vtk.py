#!/usr/bin/env python3
"""Checks a tubenet VTK PolyData file (tests/cli_test.sh): the counts of every section agree, every line
index is a point, tube polylines are continuous (consecutive nodes within MAX_SEGMENT A: no jump across a
periodic face) and cross-link lines are short (within MAX_CL A). Usage: check_vtk.py FILE TUBES NODES
MAX_SEGMENT MAX_CL; prints the number of CL lines."""
import math
import sys


def main():
    path, tubes, nodes, max_seg, max_cl = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    lines = open(path).read().split("\n")
    assert lines[0].startswith("# vtk DataFile Version"), "header"
    assert lines[2] == "ASCII" and lines[3] == "DATASET POLYDATA", "ASCII POLYDATA"
    head = lines[4].split()
    assert head[0] == "POINTS", "POINTS"
    n_points = int(head[1])
    pts = [tuple(map(float, lines[5 + i].split())) for i in range(n_points)]
    assert all(math.isfinite(c) for p in pts for c in p), "finite points"
    k = 5 + n_points
    lh = lines[k].split()
    assert lh[0] == "LINES", "LINES"
    n_cells, n_ints = int(lh[1]), int(lh[2])
    cells = [list(map(int, lines[k + 1 + c].split())) for c in range(n_cells)]
    assert sum(len(c) for c in cells) == n_ints, "LINES size"
    assert all(c[0] == len(c) - 1 and all(0 <= i < n_points for i in c[1:]) for c in cells), "line indices"
    assert n_cells >= tubes and sum(c[0] for c in cells[:tubes]) == nodes, "tube polylines hold every node"
    for c in cells[:tubes]:
        for a, b in zip(c[1:], c[2:]):
            assert math.dist(pts[a], pts[b]) < max_seg, "tube polyline jumps %g A" % math.dist(pts[a], pts[b])
    for c in cells[tubes:]:
        assert c[0] == 2 and math.dist(pts[c[1]], pts[c[2]]) < max_cl, "CL line of %g A" % math.dist(pts[c[1]], pts[c[2]])
    rest = "\n".join(lines[k + 1 + n_cells:])
    assert ("CELL_DATA %d" % n_cells) in rest and ("POINT_DATA %d" % n_points) in rest, "data sections"
    for name in ("kind", "tube", "radius", "buckled"):
        assert ("SCALARS %s " % name) in rest, name
    print(n_cells - tubes)


if __name__ == "__main__":
    main()
