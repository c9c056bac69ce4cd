#!/usr/bin/python3
"""VTK's flying edges on a raw float NRRD, for the side-by-side marching-cubes run in run.sh.
Prints JSON: median seconds over REPS, triangles, the SMP backend and thread count.

usage: vtk_flying_edges.py FILE.nrrd ISO REPS THREADS
"""
import json
import statistics
import sys
import time

import vtk

from vtk_still import read_raw_nrrd


def main():
    path, iso, reps, threads = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    vtk.vtkSMPTools.Initialize(threads)
    reader = read_raw_nrrd(path)
    times, triangles = [], 0
    for _ in range(reps):
        fe = vtk.vtkFlyingEdges3D()
        fe.SetInputConnection(reader.GetOutputPort())
        fe.SetValue(0, iso)
        fe.ComputeNormalsOff()
        fe.ComputeGradientsOff()
        fe.ComputeScalarsOff()
        t0 = time.perf_counter()
        fe.Update()
        times.append(time.perf_counter() - t0)
        triangles = fe.GetOutput().GetNumberOfCells()
    print(json.dumps({"seconds": statistics.median(times), "triangles": triangles,
                      "backend": vtk.vtkSMPTools.GetBackend(),
                      "threads": vtk.vtkSMPTools.GetEstimatedNumberOfThreads()}))


main()
