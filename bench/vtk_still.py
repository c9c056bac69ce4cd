#!/usr/bin/python3
"""VTK's mesh + depth-peeling path for the same still isoink raycasts: flying-edges isosurfaces
of the dose and target volumes, the dose transparent over the opaque target, rendered offscreen
with Mesa's software OpenGL. Prints JSON timings. Run under xvfb-run with Debian's python3-vtk9.

usage: vtk_still.py DOSE.nrrd TARGET.nrrd SIZE REPS
"""
import json
import statistics
import sys
import time

import vtk


def read_raw_nrrd(path):
    """An attached-header raw float NRRD as written by `isoink phantom --raw` (axis-aligned grid).
    Read with vtkImageReader2: Debian's VTK routes vtkNrrdReader to an MPI reader that fails."""
    fields = {}
    with open(path, "rb") as f:
        while True:
            line = f.readline().decode("latin-1").strip()
            if not line:
                break
            if ":" in line and not line.startswith("#"):
                key, value = line.split(":", 1)
                fields[key.strip()] = value.strip()
        header = f.tell()
    assert fields["type"] == "float" and fields["encoding"] == "raw", path
    dims = [int(x) for x in fields["sizes"].split()]
    dirs = [[float(x) for x in d.strip("()").split(",")] for d in fields["space directions"].split()]
    origin = [float(x) for x in fields["space origin"].strip("()").split(",")]
    reader = vtk.vtkImageReader2()
    reader.SetFileName(path)
    reader.SetHeaderSize(header)
    reader.SetDataScalarTypeToFloat()
    reader.SetDataByteOrderToLittleEndian()
    reader.SetFileDimensionality(3)
    reader.SetDataExtent(0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1)
    reader.SetDataSpacing(dirs[0][0], dirs[1][1], dirs[2][2])
    reader.SetDataOrigin(*origin)
    reader.Update()
    return reader


def contour(path, iso):
    reader = read_raw_nrrd(path)
    t0 = time.perf_counter()
    fe = vtk.vtkFlyingEdges3D()
    fe.SetInputConnection(reader.GetOutputPort())
    fe.SetValue(0, iso)
    fe.ComputeNormalsOn()
    fe.Update()
    return fe.GetOutput(), time.perf_counter() - t0


def main():
    dose_path, target_path, size, reps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    dose_mesh, t_dose = contour(dose_path, 30.0)
    target_mesh, t_target = contour(target_path, 0.0)
    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    ren.SetUseDepthPeeling(1)
    ren.SetMaximumNumberOfPeels(8)
    ren.SetOcclusionRatio(0.0)
    for mesh, color, opacity in ((target_mesh, (0.85, 0.12, 0.15), 1.0), (dose_mesh, (0.25, 0.45, 0.95), 0.3)):
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputData(mesh)
        mapper.ScalarVisibilityOff()
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        actor.GetProperty().SetColor(*color)
        actor.GetProperty().SetOpacity(opacity)
        actor.GetProperty().BackfaceCullingOff()
        ren.AddActor(actor)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.SetAlphaBitPlanes(1)
    win.SetMultiSamples(0)
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(0, 0, 0)
    cam.SetPosition(330 * 0.5736 * 0.9063, -330 * 0.8192 * 0.9063, 330 * 0.4226)  # azimuth 35, elevation 25
    cam.SetViewUp(0, 0, 1)
    cam.SetViewAngle(30)
    ren.ResetCameraClippingRange()
    t0 = time.perf_counter()
    win.Render()
    first = time.perf_counter() - t0
    again = []
    for _ in range(reps):
        cam.Azimuth(0.5)
        t0 = time.perf_counter()
        win.Render()
        again.append(time.perf_counter() - t0)
    print(json.dumps({
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
        "opengl_renderer": [l.strip() for l in win.ReportCapabilities().splitlines() if "renderer string" in l],
        "contour_seconds": t_dose + t_target,
        "triangles": dose_mesh.GetNumberOfCells() + target_mesh.GetNumberOfCells(),
        "first_render_seconds": first,
        "render_seconds_median": statistics.median(again),
        "still_seconds": t_dose + t_target + first,
        "depth_peeling_used": bool(ren.GetLastRenderingUsedDepthPeeling()),
    }))


if __name__ == "__main__":
    main()
