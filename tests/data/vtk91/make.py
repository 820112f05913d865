#!/usr/bin/python3
# make.py -- the VTK 9.1 fixtures of tests/test_formats.c: the synthetic fin
# (pvolvis gen bluntfin --dims 9x7x6, fin.xyz + fin.q, big-endian PLOT3D)
# read by VTK's vtkMultiBlockPLOT3DReader and written by VTK 9.1's own
# XML writers: with their defaults (appended base64, zlib, UInt32 headers:
# fin.vts, fin.vtm), appended raw (fin_raw.vts), inline binary
# (fin_binary.vts), ascii (fin_ascii.vts), and appended raw uncompressed
# with UInt64 headers (fin_raw64.vts).
# Run with Debian's /usr/bin/python3 and python3-vtk9 from this folder.
import vtk
assert vtk.vtkVersion.GetVTKVersion().startswith("9.1"), vtk.vtkVersion.GetVTKVersion()
r = vtk.vtkMultiBlockPLOT3DReader()
r.SetXYZFileName("fin.xyz")
r.SetQFileName("fin.q")
r.SetByteOrderToBigEndian()
r.SetBinaryFile(1)
r.SetMultiGrid(0)
r.SetHasByteCount(0)
r.SetIBlanking(0)
r.SetTwoDimensionalGeometry(0)
r.SetForceRead(1)
r.Update()
mb = r.GetOutput()
def write(name, setup):
    w = vtk.vtkXMLStructuredGridWriter()
    w.SetFileName(name)
    w.SetInputData(mb.GetBlock(0))
    setup(w)
    assert w.Write() == 1
write("fin.vts", lambda w: None)
write("fin_raw.vts", lambda w: w.SetEncodeAppendedData(0))
write("fin_binary.vts", lambda w: w.SetDataModeToBinary())
write("fin_ascii.vts", lambda w: w.SetDataModeToAscii())
def raw64(w):
    w.SetEncodeAppendedData(0)
    w.SetHeaderTypeToUInt64()
    w.SetCompressorTypeToNone()
write("fin_raw64.vts", raw64)
m = vtk.vtkXMLMultiBlockDataWriter()
m.SetFileName("fin.vtm")
m.SetInputData(mb)
assert m.Write() == 1
