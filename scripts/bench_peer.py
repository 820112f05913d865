#!/usr/bin/python3
"""bench_peer.py -- `make bench-peer`: pvolvis against what a CFD user would
otherwise pick, on the same view (same camera: eye, center, up, fov; same
image size; same thread count, 1 by default; the same local Mach number
field, exported by `pvolvis field`):

- VTK's vtkUnstructuredGridVolumeRayCastMapper: the PLOT3D grid read by
  vtkMultiBlockPLOT3DReader, the field attached as point scalars, the
  hexahedra tetrahedralized by vtkDataSetTriangleFilter, automatic
  sample-distance adjustment off;
- VTK's vtkFixedPointVolumeRayCastMapper, the fast path: the grid resampled
  to 128^3 by vtkResampleToImage (timed apart; points of the box outside
  the grid get the value -1, mapped transparent), sample distance 0.05,
  automatic adjustment off, one ray per pixel;
- a plain Embree 3 all-hits count (tests/peer/embree_count.c): a BVH over
  every face as two triangles (its build timed apart), every hit of the
  same rays counted by an intersection filter, a process per round.

Both VTK mappers render offscreen (under Xvfb) with the config's transfer
functions on vtkColorTransferFunction and vtkPiecewiseFunction; their
first render (which builds the mappers' structures) is timed apart.
pvolvis runs as `pvolvis render` per round: its whole frame (frame_s: item
buffer, walk, compositing) and its whole process (wall time of the
command) are kept.  Set-up is printed first; the contenders run in
interleaved rounds (each once per round, shuffled, seed 1), summarised by
min, median, max and spread; the ratios peer / pvolvis are paired within
each round, printed against the targets, with the host's load over the
rounds.  Writes OUT/peer.txt (by the caller), peer.csv, peer_vtk.png and
peer_vtk_fixed.png.
Usage: bench_peer.py BUILD CONFIG [REPS [THREADS [OUT]]]   (under xvfb-run)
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

FP_DIMS = 128       # the resampled grid of the fixed-point ray caster
FP_SAMPLE = 0.05    # its sample distance (world units)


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
    threads = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    out = sys.argv[5] if len(sys.argv) > 5 else "results/peer"
    counter = os.path.join(build, "peer", "embree_count")
    if not os.access(counter, os.X_OK):
        sys.stderr.write("bench-peer: %s not found: expected the Embree counter built by make\n" % counter)
        return 3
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
    print("  peers    VTK %s vtkUnstructuredGridVolumeRayCastMapper, tetrahedralized, auto sample distances off, offscreen"
          % vtk.vtkVersion.GetVTKVersion())
    print("           VTK %s vtkFixedPointVolumeRayCastMapper on the grid resampled to %d^3 (vtkResampleToImage), "
          "sample distance %g, auto sample distances off, offscreen" % (vtk.vtkVersion.GetVTKVersion(), FP_DIMS, FP_SAMPLE))
    print("           Embree all-hits count (%s): every face as two triangles, an intersection filter counting every hit"
          % counter)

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

    # ---- VTK's fixed-point ray caster on the resampled grid: the same
    # camera, the same transfer functions, the box outside the grid
    # transparent
    t0 = time.perf_counter()
    rs = vtk.vtkResampleToImage()
    rs.SetInputDataObject(sg)
    rs.SetSamplingDimensions(FP_DIMS, FP_DIMS, FP_DIMS)
    rs.UseInputBoundsOn()
    rs.Update()
    calc = vtk.vtkArrayCalculator()
    calc.SetInputConnection(rs.GetOutputPort())
    calc.SetAttributeTypeToPointData()
    calc.AddScalarArrayName("mach")
    calc.AddScalarArrayName("vtkValidPointMask")
    calc.SetFunction("mach * vtkValidPointMask + vtkValidPointMask - 1")
    calc.SetResultArrayName("machm")
    calc.SetResultArrayType(vtk.VTK_FLOAT)
    calc.Update()
    img = calc.GetOutput()
    img.GetPointData().SetActiveScalars("machm")
    t_resample = time.perf_counter() - t0
    ctf2 = vtk.vtkColorTransferFunction()
    otf2 = vtk.vtkPiecewiseFunction()
    ctf2.DeepCopy(ctf)
    otf2.DeepCopy(otf)
    ctf2.AddRGBPoint(-1, 0, 0, 0)
    otf2.AddPoint(-1, 0)
    prop2 = vtk.vtkVolumeProperty()
    prop2.SetColor(ctf2)
    prop2.SetScalarOpacity(otf2)
    prop2.SetScalarOpacityUnitDistance(prop.GetScalarOpacityUnitDistance())
    prop2.SetInterpolationTypeToLinear()
    prop2.ShadeOff()
    fp = vtk.vtkFixedPointVolumeRayCastMapper()
    fp.SetInputData(img)
    fp.SetAutoAdjustSampleDistances(0)
    fp.SetLockSampleDistanceToInputSpacing(0)
    fp.SetSampleDistance(FP_SAMPLE)
    fp.SetImageSampleDistance(1.0)
    fp.SetNumberOfThreads(threads)
    vol2 = vtk.vtkVolume()
    vol2.SetMapper(fp)
    vol2.SetProperty(prop2)
    ren2 = vtk.vtkRenderer()
    ren2.AddVolume(vol2)
    ren2.SetBackground(0, 0, 0)
    cam2 = ren2.GetActiveCamera()
    cam2.SetPosition(*vec(view["eye"]))
    cam2.SetFocalPoint(*vec(view["center"]))
    cam2.SetViewUp(*vec(view.get("up", "0 0 1")))
    cam2.SetViewAngle(float(view.get("fov", "30")))
    ren2.ResetCameraClippingRange()
    win2 = vtk.vtkRenderWindow()
    win2.SetOffScreenRendering(1)
    win2.AddRenderer(ren2)
    win2.SetSize(W, H)
    t0 = time.perf_counter()
    win2.Render()
    t_first_fp = time.perf_counter() - t0

    def render_ours():
        js = os.path.join(tmp, "st.json")
        t0 = time.perf_counter()
        subprocess.run([os.path.join(build, "pvolvis"), "render", "--config", cfgpath, "--threads", str(threads),
                        "--out", os.path.join(tmp, "ours.png"), "--stats", js], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        st = json.load(open(js))
        st["process_s"] = wall
        return st

    def render_vtk(w, c, v):
        c.Modified()
        v.Modified()
        t0 = time.perf_counter()
        w.Render()
        return time.perf_counter() - t0

    def count_embree():
        t0 = time.perf_counter()
        r = subprocess.run([counter, cfgpath, str(threads)], check=True, stdout=subprocess.PIPE,
                           stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        e = json.loads(r.stdout.decode())
        e["process_s"] = wall
        return e

    # ---- interleaved rounds: each contender once per round, in a shuffled
    # order (seed 1); the ratio paired within each round; the host's load
    # (/proc/stat, steal included) over each round
    st = render_ours()  # warm-up (page cache), untimed
    em = count_embree()
    rng = random.Random(1)
    names = ["ours", "vtk", "vtk_fixed", "embree"]
    got = {k: [] for k in ["ours_frame", "ours_process", "ours_itembuf", "ours_walk", "vtk", "vtk_fixed",
                           "embree_trace", "embree_bvh", "embree_process"]}
    ratios = {k: [] for k in ["vtk", "vtk_fixed", "embree_trace", "embree_process"]}
    loads, steals = [], []
    for _ in range(reps):
        order = list(names)
        rng.shuffle(order)
        s0 = cpu_marks()
        r = {}
        for who in order:
            if who == "ours":
                st = render_ours()
                r["ours_frame"], r["ours_process"] = st["frame_s"], st["process_s"]
                r["ours_itembuf"], r["ours_walk"] = st["itembuf_s"], st["walk_s"]
            elif who == "vtk":
                r["vtk"] = render_vtk(win, cam, vol)
            elif who == "vtk_fixed":
                r["vtk_fixed"] = render_vtk(win2, cam2, vol2)
            else:
                em = count_embree()
                r["embree_trace"], r["embree_bvh"], r["embree_process"] = em["trace_s"], em["bvh_s"], em["process_s"]
        s1 = cpu_marks()
        for k in got:
            got[k].append(r[k])
        ratios["vtk"].append(r["vtk"] / r["ours_frame"])
        ratios["vtk_fixed"].append(r["vtk_fixed"] / r["ours_frame"])
        ratios["embree_trace"].append(r["embree_trace"] / r["ours_frame"])
        ratios["embree_process"].append(r["embree_process"] / r["ours_process"])
        tot = s1[2] - s0[2]
        loads.append((s1[0] - s0[0]) / tot if tot > 0 else -1)
        steals.append((s1[1] - s0[1]) / tot if tot > 0 else -1)
    os.makedirs(out, exist_ok=True)
    for w, name in ((win, "peer_vtk.png"), (win2, "peer_vtk_fixed.png")):
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(w)
        grab.Update()
        png = vtk.vtkPNGWriter()
        png.SetFileName(os.path.join(out, name + ".tmp.png"))
        png.SetInputConnection(grab.GetOutputPort())
        png.Write()
        os.replace(os.path.join(out, name + ".tmp.png"), os.path.join(out, name))

    def row(label, v, note=""):
        print("%-50s %10.4f %10.4f %10.4f %8.3f%s" % (label, min(v), statistics.median(v), max(v), max(v) / min(v), note))

    def once(label, v):
        print("%-50s %10.4f" % (label, v))

    def target(ok):
        return "met" if ok else "NOT MET"

    print()
    print("%-50s %10s %10s %10s %8s" % ("measure (seconds)", "min", "median", "max", "spread"))
    row("pvolvis frame (item buffer + walk)", got["ours_frame"])
    row("  its item buffer", got["ours_itembuf"])
    row("  its walk", got["ours_walk"])
    row("pvolvis whole process (pvolvis render)", got["ours_process"])
    once("VTK tetrahedralization (once)", t_tet)
    once("VTK unstructured: first render (builds the mapper)", t_first)
    row("VTK unstructured render", got["vtk"])
    once("VTK resample to %d^3 (once, not in the ratio)" % FP_DIMS, t_resample)
    once("VTK fixed point: first render", t_first_fp)
    row("VTK fixed-point render", got["vtk_fixed"])
    row("Embree BVH build (not in the trace ratio)", got["embree_bvh"])
    row("Embree all-hits trace", got["embree_trace"])
    row("Embree whole process", got["embree_process"])
    print()
    print("%-50s %10s %10s %10s %8s" % ("ratio, paired within each round", "min", "median", "max", "spread"))
    tg = {"vtk": 10, "vtk_fixed": 5, "embree_trace": None, "embree_process": 4}
    lab = {"vtk": "VTK unstructured / pvolvis frame", "vtk_fixed": "VTK fixed point / pvolvis frame",
           "embree_trace": "Embree trace / pvolvis frame", "embree_process": "Embree process / pvolvis process"}
    for k in ratios:
        med = statistics.median(ratios[k])
        row(lab[k], ratios[k], "" if tg[k] is None else "  target >= %dx: %s" % (tg[k], target(med >= tg[k])))
    print("  threads %d on every side; other work during the rounds (busy CPU time, this process's and the "
          "contenders' included): median %.0f%%, steal at most %.1f%%" % (threads, 100 * statistics.median(loads),
                                                                          100 * max(steals)))
    print("  pvolvis: %d pixels covered, %d walls (%.3f per ray); Embree: %d hits of %d triangles; VTK: %d tetrahedra"
          % (st["pixels_covered"], st["walls"], st["walls_per_ray"], em["hits"], em["triangles"], ug.GetNumberOfCells()))
    rows = [("pvolvis_frame_s", got["ours_frame"]), ("pvolvis_itembuf_s", got["ours_itembuf"]),
            ("pvolvis_walk_s", got["ours_walk"]), ("pvolvis_process_s", got["ours_process"]),
            ("vtk_tetrahedralize_s", [t_tet]), ("vtk_first_render_s", [t_first]), ("vtk_render_s", got["vtk"]),
            ("vtk_resample_s", [t_resample]), ("vtk_fixed_first_render_s", [t_first_fp]),
            ("vtk_fixed_render_s", got["vtk_fixed"]), ("embree_bvh_s", got["embree_bvh"]),
            ("embree_trace_s", got["embree_trace"]), ("embree_process_s", got["embree_process"]),
            ("vtk_over_pvolvis_frame", ratios["vtk"]), ("vtk_fixed_over_pvolvis_frame", ratios["vtk_fixed"]),
            ("embree_trace_over_pvolvis_frame", ratios["embree_trace"]),
            ("embree_process_over_pvolvis_process", ratios["embree_process"])]
    tmpcsv = os.path.join(out, "peer.csv.tmp")
    with open(tmpcsv, "w") as f:
        f.write("measure,min,median,max,spread\n")
        for name, v in rows:
            f.write("%s,%.6f,%.6f,%.6f,%.4f\n" % (name, min(v), statistics.median(v), max(v),
                                                   max(v) / min(v) if min(v) > 0 else 1))
        f.write("threads,%d,%d,%d,1\n" % (threads, threads, threads))
        f.write("rounds,%d,%d,%d,1\n" % (reps, reps, reps))
        f.write("pvolvis_walls,%d,%d,%d,1\n" % (st["walls"], st["walls"], st["walls"]))
        f.write("embree_hits,%d,%d,%d,1\n" % (em["hits"], em["hits"], em["hits"]))
        f.write("host_busy_fraction,%.4f,%.4f,%.4f,\n" % (min(loads), statistics.median(loads), max(loads)))
    os.replace(tmpcsv, os.path.join(out, "peer.csv"))
    ok = st["lost_rays"] == 0
    print("VALIDATED" if ok else "NOT VALIDATED")
    return 0 if ok else 8


if __name__ == "__main__":
    sys.exit(main())
