#!/usr/bin/python3
"""analytic.py -- the camera and the compositing of pvolvis and VTK agree on a
simple analytic volume, so the differences on the accuracy chart are VTK's
model (opacity correction, interpolation, resampling), not the camera.

A box [0,1]^3 (a 9^3 curvilinear grid, axis-aligned) of constant density 1,
constant colour and opacity per unit length: every ray's colour is
colour * (1 - (1 - a)^(L / unit)) for its chord L, so an image depends only on
the camera and the chord lengths.  Rendered by `pvolvis render` and by VTK's
vtkFixedPointVolumeRayCastMapper (the same box as vtkImageData) and
vtkUnstructuredGridVolumeRayCastMapper (tetrahedralized), from an oblique
eye, each against the exact image computed here from camera.c's model:
pvolvis to 1/255, VTK's silhouette to a quarter pixel (centroid) and 3%
(covered pixels) with a small colour RMSE; the same VTK render with the fov
1.5 degrees off must fail that check (it can fail).  VTK's unstructured
mapper casts through pixel corners, not centres: it is matched against
the exact image of that convention, and its half-pixel shift printed.
Usage: analytic.py PVOLVIS TMPDIR   (under xvfb-run; exit 0 pass, 1 fail)
"""
import math
import os
import struct
import subprocess
import sys

import vtk

N = 9
EYE, CENTER, UP, FOV, W, H = (2.2, 1.7, 2.9), (0.5, 0.5, 0.5), (0, 1, 0), 30.0, 96, 96
UNIT, A, RGB = 0.5, 0.3, (1.0, 0.5, 0.25)


def write_box(d):
    n = N ** 3
    xs = [i / (N - 1) for i in range(N)]
    x, y, z = [], [], []
    for k in range(N):
        for j in range(N):
            for i in range(N):
                x.append(xs[i]); y.append(xs[j]); z.append(xs[k])
    with open(os.path.join(d, "box.xyz"), "wb") as f:
        f.write(struct.pack(">3i", N, N, N))
        f.write(struct.pack(">%df" % (3 * n), *(x + y + z)))
    with open(os.path.join(d, "box.q"), "wb") as f:
        f.write(struct.pack(">3i", N, N, N))
        f.write(struct.pack(">4f", 0.5, 0, 1e6, 0))
        f.write(struct.pack(">%df" % (5 * n), *([1.0] * n + [0.0] * (3 * n) + [2.5] * n)))
    with open(os.path.join(d, "box.ini"), "w") as f:
        f.write("[grid]\nxyz = box.xyz\nq = box.q\nfunction = density\n[view]\n")
        f.write("eye = %g %g %g\ncenter = %g %g %g\nup = %g %g %g\nfov = %g\nwidth = %d\nheight = %d\n"
                % (EYE + CENTER + UP + (FOV, W, H)))
        f.write("[transfer]\ncolour = 0 %g %g %g, 2 %g %g %g\nopacity = 0 %g, 2 %g\n" % (RGB + RGB + (A, A)))
        f.write("[render]\nunit = %g\n" % UNIT)


def rgb(img):
    a = img.GetPointData().GetScalars()
    c = a.GetNumberOfComponents()
    return [int(a.GetComponent(i, k)) for i in range(a.GetNumberOfTuples()) for k in range(3 if c >= 3 else c)]


def prop():
    ctf = vtk.vtkColorTransferFunction()
    ctf.AddRGBPoint(0, *RGB)
    ctf.AddRGBPoint(2, *RGB)
    otf = vtk.vtkPiecewiseFunction()
    otf.AddPoint(0, A)
    otf.AddPoint(2, A)
    p = vtk.vtkVolumeProperty()
    p.SetColor(ctf)
    p.SetScalarOpacity(otf)
    p.SetScalarOpacityUnitDistance(UNIT)
    p.SetInterpolationTypeToLinear()
    p.ShadeOff()
    return p


def render_vtk(mapper, fov):
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop())
    ren = vtk.vtkRenderer()
    ren.AddVolume(vol)
    ren.SetBackground(0, 0, 0)
    cam = ren.GetActiveCamera()
    cam.SetPosition(*EYE)
    cam.SetFocalPoint(*CENTER)
    cam.SetViewUp(*UP)
    cam.SetViewAngle(fov)
    ren.ResetCameraClippingRange()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(W, H)
    win.Render()
    g = vtk.vtkWindowToImageFilter()
    g.SetInput(win)
    g.SetInputBufferTypeToRGB()
    g.ReadFrontBufferOff()
    g.Update()
    return rgb(g.GetOutput())


def analytic(offset=0.5):
    """The exact image, bottom row first (VTK's order): camera.c's rays, the box's chords."""
    def unit3(v):
        n = math.sqrt(sum(x * x for x in v))
        return [x / n for x in v]
    f = unit3([CENTER[i] - EYE[i] for i in range(3)])
    r = unit3([f[1] * UP[2] - f[2] * UP[1], f[2] * UP[0] - f[0] * UP[2], f[0] * UP[1] - f[1] * UP[0]])
    u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
    h = math.tan(FOV * math.pi / 360)
    w = h * W / H
    out = []
    for row in range(H):
        y = H - 1 - row
        for x in range(W):
            a, b = (2 * (x + offset) / W - 1) * w, (1 - 2 * (y + 1 - offset) / H) * h
            d = unit3([f[i] + a * r[i] + b * u[i] for i in range(3)])
            t0, t1 = -1e30, 1e30
            for i in range(3):
                if abs(d[i]) < 1e-15:
                    if not 0 <= EYE[i] <= 1:
                        t0, t1 = 1, 0
                    continue
                ta, tb = sorted(((0 - EYE[i]) / d[i], (1 - EYE[i]) / d[i]))
                t0, t1 = max(t0, ta), min(t1, tb)
            al = 1 - (1 - A) ** (max(0.0, t1 - t0) / UNIT)
            out += [int(round(255 * c * al)) for c in RGB]
    return out


def compare(a, b):
    """colour RMSE, largest difference (of 255), the covered pixels' count ratio and centroid shift (pixels)."""
    se = sum((x - y) ** 2 for x, y in zip(a, b))
    md = max(abs(x - y) for x, y in zip(a, b))
    def cov(im):  # pixels of at least 32/255 in some channel: the silhouette, not the faint corners
        c = [i for i in range(W * H) if max(im[3 * i:3 * i + 3]) >= 32]
        return len(c), sum(i % W for i in c) / max(1, len(c)), sum(i // W for i in c) / max(1, len(c))
    na, xa, ya = cov(a)
    nb, xb, yb = cov(b)
    compare.shift = (xb - xa, yb - ya)
    return math.sqrt(se / len(a)) / 255.0, md, nb / max(1, na), math.hypot(xb - xa, yb - ya)


def main():
    pv, d = sys.argv[1], sys.argv[2]
    write_box(d)
    subprocess.run([pv, "render", "--config", os.path.join(d, "box.ini"), "--threads", "1",
                    "--out", os.path.join(d, "pv.png")], check=True, stdout=subprocess.DEVNULL)
    r = vtk.vtkPNGReader()
    r.SetFileName(os.path.join(d, "pv.png"))
    r.Update()
    ours = rgb(r.GetOutput())
    img = vtk.vtkImageData()
    img.SetDimensions(N, N, N)
    img.SetSpacing(1.0 / (N - 1), 1.0 / (N - 1), 1.0 / (N - 1))
    arr = vtk.vtkFloatArray()
    arr.SetNumberOfTuples(N ** 3)
    arr.Fill(1.0)
    img.GetPointData().SetScalars(arr)
    fp = vtk.vtkFixedPointVolumeRayCastMapper()
    fp.SetInputData(img)
    fp.SetAutoAdjustSampleDistances(0)
    fp.SetSampleDistance(0.002)
    fp.SetImageSampleDistance(1.0)
    tet = vtk.vtkDataSetTriangleFilter()
    tet.SetInputData(img)
    tet.Update()
    def ug_mapper():  # a new one per render window (one shared between windows crashes VTK 9.1)
        m = vtk.vtkUnstructuredGridVolumeRayCastMapper()
        m.SetInputData(tet.GetOutput())
        m.SetAutoAdjustSampleDistances(0)
        return m
    exact = analytic()
    fails = 0
    e, md, nr, sh = compare(exact, ours)
    ok = md <= 1
    print("%s: pvolvis against the exact image: largest difference %d/255 (at most 1), colour RMSE %.5f"
          % ("ok" if ok else "FAIL", md, e))
    fails += not ok
    # vtkUnstructuredGridVolumeRayCastMapper's image sits half a pixel right and
    # up of the pixel centres (its rays go through pixel corners): it is
    # matched against the exact image of that convention, and the shift shown
    e, md, nr, sh = compare(exact, render_vtk(ug_mapper(), FOV))
    print("note: VTK unstructured against the exact image at pixel centres: silhouette centroid moved %.2f px "
          "(x %+.2f, y %+.2f up)" % ((sh,) + compare.shift))
    corners = analytic(0.0)
    for name, m, rmax, ex, smax in (("fixed point", fp, 0.012, exact, 0.25), ("unstructured (pixel corners)", None, 0.03, corners, 0.4)):
        e, md, nr, sh = compare(ex, render_vtk(m or ug_mapper(), FOV))
        ok = e <= rmax and abs(nr - 1) <= 0.03 and sh <= smax
        print("%s: VTK %s against the exact image: colour RMSE %.4f (at most %.3f), largest %d/255, covered pixels "
              "x %.3f (within 3%%), silhouette centroid moved %.3f px (at most %.2f)"
              % ("ok" if ok else "FAIL", name, e, rmax, md, nr, sh, smax) + " (x %+.2f, y %+.2f up)" % compare.shift)
        fails += not ok
    e, md, nr, sh = compare(exact, render_vtk(fp, FOV + 1.5))
    bad = not (e <= 0.012 and abs(nr - 1) <= 0.03 and sh <= 0.25)
    print("%s: the same check fails VTK with the fov 1.5 degrees off: colour RMSE %.4f, covered pixels x %.3f, "
          "centroid moved %.3f px" % ("ok" if bad else "FAIL", e, nr, sh))
    fails += not bad
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
