"""Renders one snapshot of a tamis run folder to a PNG with VTK (what ParaView reads).

The particles are drawn as spheres of their diameter coloured by their speed |velocity|, the
bed as translucent grey spheres, offscreen. From the repository root:

    cargo run --release -p tamis-cli -- run target/snap.toml --out target/snap   # see docs/outputs.md
    pip install vtk
    python3 docs/img/render_snapshot.py target/snap docs/img/snapshot.png --index 4

`tamis run` folds its snapshots' positions into the periodic box; for a series of unwrapped
positions (`Snapshot::from_view`), `--box LO HI` folds x and y into [LO, HI) for the picture.

(Where offscreen rendering needs an X server: `xvfb-run -a python3 docs/img/...`.)
"""

import argparse
import os
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy


def read(path):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def spheres(grid, resolution):
    """Glyphs of unit-diameter spheres scaled by the `diameter` point array."""
    grid.GetPointData().SetActiveScalars("diameter")
    src = vtk.vtkSphereSource()
    src.SetRadius(0.5)
    src.SetThetaResolution(resolution)
    src.SetPhiResolution(resolution)
    g = vtk.vtkGlyph3D()
    g.SetInputData(grid)
    g.SetSourceConnection(src.GetOutputPort())
    g.SetScaleModeToScaleByScalar()
    g.SetScaleFactor(1.0)
    g.OrientOff()
    g.Update()
    return g


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", nargs="?", default=os.path.join("target", "snapshot-demo"))
    ap.add_argument("png", nargs="?", default=os.path.join("docs", "img", "snapshot.png"))
    ap.add_argument("--index", type=int, default=-1, help="snapshot to render (default: last)")
    ap.add_argument("--box", type=float, nargs=2, metavar=("LO", "HI"),
                    help="fold x and y into the lateral periodic box [LO, HI), m")
    args = ap.parse_args()

    # The collection lists the snapshots with their times (paths relative to the run folder).
    tree = ET.parse(os.path.join(args.run, "particles.pvd"))
    sets = tree.getroot().find("Collection").findall("DataSet")
    chosen = sets[args.index]
    time = float(chosen.get("timestep"))
    particles = read(os.path.join(args.run, chosen.get("file")))
    bed = read(os.path.join(args.run, "bed.vtu"))
    print(f"{chosen.get('file')}: t = {time} s, {particles.GetNumberOfPoints()} particles, "
          f"{bed.GetNumberOfPoints()} bed spheres")

    if args.box:
        lo, hi = args.box
        pts = vtk_to_numpy(particles.GetPoints().GetData())
        pts[:, :2] = lo + (pts[:, :2] - lo) % (hi - lo)
        particles.GetPoints().Modified()

    vel = vtk_to_numpy(particles.GetPointData().GetArray("velocity"))
    speed = (vel ** 2).sum(axis=1) ** 0.5
    arr = numpy_to_vtk(speed, deep=True)
    arr.SetName("speed")
    particles.GetPointData().AddArray(arr)

    pg = spheres(particles, 16)
    pm = vtk.vtkPolyDataMapper()
    pm.SetInputConnection(pg.GetOutputPort())
    pm.SetScalarModeToUsePointFieldData()
    pm.SelectColorArray("speed")
    pm.SetScalarRange(0.0, max(float(speed.max()), 1e-9))
    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.667, 0.0)
    lut.Build()
    pm.SetLookupTable(lut)
    pa = vtk.vtkActor()
    pa.SetMapper(pm)

    bg = spheres(bed, 24)
    bm = vtk.vtkPolyDataMapper()
    bm.SetInputConnection(bg.GetOutputPort())
    bm.ScalarVisibilityOff()
    ba = vtk.vtkActor()
    ba.SetMapper(bm)
    ba.GetProperty().SetColor(0.75, 0.75, 0.78)
    ba.GetProperty().SetOpacity(0.22)

    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("|v| (m/s)")
    bar.SetNumberOfLabels(4)
    bar.SetWidth(0.08)
    bar.SetHeight(0.5)
    bar.SetPosition(0.88, 0.25)

    text = vtk.vtkTextActor()
    text.SetInput(f"t = {time:.2f} s, {particles.GetNumberOfPoints()} particles")
    text.GetTextProperty().SetFontSize(20)
    text.GetTextProperty().SetColor(0.1, 0.1, 0.1)
    text.SetPosition(12, 12)

    ren = vtk.vtkRenderer()
    ren.SetBackground(1.0, 1.0, 1.0)
    ren.AddActor(ba)
    ren.AddActor(pa)
    ren.AddViewProp(bar)
    ren.AddViewProp(text)
    # Translucent bed: depth peeling orders the transparent spheres correctly.
    ren.SetUseDepthPeeling(1)
    ren.SetMaximumNumberOfPeels(8)

    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetAlphaBitPlanes(1)
    win.SetMultiSamples(0)
    win.AddRenderer(ren)
    win.SetSize(1000, 800)

    # An oblique view from the side and a little above, z up (the camera's default looks down
    # z, along the view-up we want, so it is placed explicitly).
    x0, x1, y0, y1, z0, z1 = bed.GetBounds()
    centre = ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2)
    cam = ren.GetActiveCamera()
    cam.SetFocalPoint(*centre)
    cam.SetPosition(centre[0] + 1.0, centre[1] - 1.6, centre[2] + 0.9)
    cam.SetViewUp(0, 0, 1)
    ren.ResetCamera()
    cam.Zoom(1.05)
    win.Render()

    shot = vtk.vtkWindowToImageFilter()
    shot.SetInput(win)
    shot.Update()
    out = vtk.vtkPNGWriter()
    out.SetFileName(args.png)
    out.SetInputConnection(shot.GetOutputPort())
    out.Write()
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
