#!/usr/bin/python3
"""bench_peer.py -- `make bench-peer`: pvolvis against the renderer a CFD user
would otherwise pick, VTK's vtkUnstructuredGridVolumeRayCastMapper, on the
same view: same camera (eye, center, up, fov), same image size, same thread
count, the same local Mach number field (exported by `pvolvis field`).

VTK side: the PLOT3D grid read by vtkMultiBlockPLOT3DReader, the field
attached as point scalars, the hexahedra tetrahedralized by
vtkDataSetTriangleFilter, rendered offscreen (under Xvfb) with automatic
sample-distance adjustment off, the config's transfer functions mapped onto
vtkColorTransferFunction and vtkPiecewiseFunction.  The first render (which
builds the mapper's structures) is timed apart from the repeated ones.

Set-up is printed first; the two sides run in interleaved rounds (each
once per round, shuffled), summarised by min, median, max and spread; the
ratio VTK / pvolvis is paired within each round and its median printed
against the target (>= 10x), with the host's load over the rounds.
Usage: bench_peer.py BUILD CONFIG [REPS]   (run under xvfb-run)
"""
import configparser
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time

import vtk


def vec(s):
    return [float(x) for x in s.replace(",", " ").split()]


def points(s, per):
    out = []
    for part in s.split(","):
        v = [float(x) for x in part.split()]
        if len(v) == per:
            out.append(v)
    return out


def cpu_marks():
    """busy, steal and total jiffies of /proc/stat's cpu line."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    v += [0] * (8 - len(v))
    total = sum(v[:8])
    return total - v[3] - v[4], v[7], total


def main():
    build, cfgpath = sys.argv[1], sys.argv[2]
    reps = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    threads = os.cpu_count()
    cfg = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cfg.read(cfgpath)
    base = os.path.dirname(cfgpath)
    xyz = os.path.normpath(os.path.join(base, cfg["grid"]["xyz"]))
    q = os.path.normpath(os.path.join(base, cfg["grid"]["q"]))
    if not (os.path.exists(xyz) and os.path.exists(q)):
        sys.stderr.write("bench-peer: %s or %s not found: the peer comparison needs the real blunt fin\n" % (xyz, q))
        return 3
    view = cfg["view"]
    W, H = int(view.get("width", "501")), int(view.get("height", "501"))
    print("pvolvis bench-peer")
    print("  data     %s + %s, local Mach number" % (xyz, q))
    print("  view     %s, %d x %d, %d threads on both sides, %d repetitions" % (cfgpath, W, H, threads, reps))
    print("  peer     VTK %s vtkUnstructuredGridVolumeRayCastMapper, tetrahedralized, auto sample distances off, offscreen"
          % vtk.vtkVersion.GetVTKVersion())

    tmp = tempfile.mkdtemp(prefix="pvpeer")
    field = os.path.join(tmp, "mach.f32")
    subprocess.run([os.path.join(build, "pvolvis"), "field", "--xyz", xyz, "--q", q, "--function",
                    cfg["grid"].get("function", "mach"), "--out", field], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)

    # ---- VTK
    rd = vtk.vtkMultiBlockPLOT3DReader()
    rd.SetXYZFileName(xyz)
    rd.BinaryFileOn()
    rd.SetByteOrderToBigEndian()
    rd.MultiGridOff()
    rd.HasByteCountOff()
    rd.IBlankingOff()
    rd.SetForceRead(1)
    rd.Update()
    sg = rd.GetOutput().GetBlock(0)
    import array
    vals = array.array("f")
    with open(field, "rb") as f:
        vals.frombytes(f.read())
    if sys.byteorder != "little":
        vals.byteswap()
    arr = vtk.vtkFloatArray()
    arr.SetName("mach")
    arr.SetNumberOfTuples(len(vals))
    for i, v in enumerate(vals):
        arr.SetValue(i, v)
    sg.GetPointData().SetScalars(arr)
    t0 = time.perf_counter()
    tet = vtk.vtkDataSetTriangleFilter()
    tet.SetInputData(sg)
    tet.Update()
    t_tet = time.perf_counter() - t0
    ug = tet.GetOutput()

    ctf = vtk.vtkColorTransferFunction()
    otf = vtk.vtkPiecewiseFunction()
    tr = cfg["transfer"] if cfg.has_section("transfer") else {}
    for v, r, g, b in points(tr.get("colour", "0 0 0 1, 3.4 1 0 0"), 4):
        ctf.AddRGBPoint(v, r, g, b)
    for v, a in points(tr.get("opacity", "0 0, 3.4 0.1"), 2):
        otf.AddPoint(v, a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    diag = ug.GetLength()
    unit = float(cfg["render"].get("unit", "0")) if cfg.has_section("render") else 0
    prop.SetScalarOpacityUnitDistance(unit if unit > 0 else 0.02 * diag)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
    mapper.SetInputData(ug)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetNumberOfThreads(threads)
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.AddVolume(vol)
    ren.SetBackground(0, 0, 0)
    cam = ren.GetActiveCamera()
    cam.SetPosition(*vec(view["eye"]))
    cam.SetFocalPoint(*vec(view["center"]))
    cam.SetViewUp(*vec(view.get("up", "0 0 1")))
    cam.SetViewAngle(float(view.get("fov", "30")))
    ren.ResetCameraClippingRange()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(W, H)
    t0 = time.perf_counter()
    win.Render()
    t_first = time.perf_counter() - t0

    def render_ours():
        js = os.path.join(tmp, "st.json")
        subprocess.run([os.path.join(build, "pvolvis"), "render", "--config", cfgpath, "--threads", str(threads),
                        "--out", os.path.join(tmp, "ours.png"), "--stats", js], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return json.load(open(js))

    def render_vtk():
        cam.Modified()
        vol.Modified()
        t0 = time.perf_counter()
        win.Render()
        return time.perf_counter() - t0

    # ---- interleaved rounds: each contender once per round, in a shuffled
    # order (seed 1); the ratio paired within each round; the host's load
    # (/proc/stat, steal included) over each round
    st = render_ours()  # warm-up (page cache), untimed
    rng = random.Random(1)
    ours, peer, ratios, loads, steals = [], [], [], [], []
    for _ in range(reps):
        order = ["ours", "vtk"]
        rng.shuffle(order)
        s0 = cpu_marks()
        got = {}
        for who in order:
            if who == "ours":
                st = render_ours()
                got[who] = st["elapsed_s"]
            else:
                got[who] = render_vtk()
        s1 = cpu_marks()
        ours.append(got["ours"])
        peer.append(got["vtk"])
        ratios.append(got["vtk"] / got["ours"])
        tot = s1[2] - s0[2]
        loads.append((s1[0] - s0[0]) / tot if tot > 0 else -1)
        steals.append((s1[1] - s0[1]) / tot if tot > 0 else -1)
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.Update()
    png = vtk.vtkPNGWriter()
    os.makedirs("results/bench", exist_ok=True)
    png.SetFileName("results/bench/peer_vtk.png.tmp.png")
    png.SetInputConnection(grab.GetOutputPort())
    png.Write()
    os.replace("results/bench/peer_vtk.png.tmp.png", "results/bench/peer_vtk.png")

    om, omd = min(ours), statistics.median(ours)
    vm, vmd = min(peer), statistics.median(peer)
    ratio = statistics.median(ratios)
    print()
    print("%-46s %10s %10s %10s %8s" % ("measure (seconds)", "min", "median", "max", "spread"))
    print("%-46s %10.4f %10.4f %10.4f %8.3f" % ("pvolvis image computation", om, omd, max(ours), max(ours) / om))
    print("%-46s %10.4f %10s" % ("VTK tetrahedralization (once)", t_tet, ""))
    print("%-46s %10.4f %10s" % ("VTK first render (builds the mapper)", t_first, ""))
    print("%-46s %10.4f %10.4f %10.4f %8.3f" % ("VTK render", vm, vmd, max(peer), max(peer) / vm))
    print("%-46s %10.2f %9.1fx %10.2f %8.3f  target >= 10x: %s" % ("VTK / pvolvis (paired rounds)", min(ratios), ratio,
          max(ratios), max(ratios) / min(ratios), "met" if ratio >= 10 else "NOT MET"))
    print("  other work during the rounds (busy CPU time, this process's and pvolvis's included): median %.0f%%, "
          "steal at most %.1f%%" % (100 * statistics.median(loads), 100 * max(steals)))
    print("  pvolvis: %d pixels covered, %.3f walls per ray; VTK: %d tetrahedra"
          % (st["pixels_covered"], st["walls_per_ray"], ug.GetNumberOfCells()))
    rows = [("pvolvis_s", om, omd, max(ours)), ("vtk_tetrahedralize_s", t_tet, t_tet, t_tet),
            ("vtk_first_render_s", t_first, t_first, t_first), ("vtk_render_s", vm, vmd, max(peer)),
            ("vtk_over_pvolvis", min(ratios), ratio, max(ratios))]
    with open("results/bench/peer.csv.tmp", "w") as f:
        f.write("measure,min,median,max,spread\n")
        for r in rows:
            f.write("%s,%.6f,%.6f,%.6f,%.4f\n" % (r + (r[3] / r[1] if r[1] > 0 else 1,)))
        f.write("threads,%d,%d,%d,1\n" % (threads, threads, threads))
        f.write("rounds,%d,%d,%d,1\n" % (reps, reps, reps))
        f.write("host_busy_fraction,%.4f,%.4f,%.4f,\n" % (min(loads), statistics.median(loads), max(loads)))
    os.replace("results/bench/peer.csv.tmp", "results/bench/peer.csv")
    print("VALIDATED" if st["lost_rays"] == 0 else "NOT VALIDATED")
    return 0 if st["lost_rays"] == 0 else 8


if __name__ == "__main__":
    sys.exit(main())
