#!/usr/bin/env python3
"""Writes the seed corpora of fuzz/corpus/ (small valid inputs; rerun to regenerate).

off/, ply/, obj/, stl/ and vtk/: the octahedron and the icosahedron (12 vertices) and its first
subdivision on the unit sphere (42 vertices), in OFF, in PLY ascii, binary little- and big-endian,
in OBJ (plain, and with normals, texture coordinates and relative indices), in STL (ASCII and
binary, one binary with a header starting "solid"), in legacy VTK (4.2
ASCII, 5.1 ASCII with METADATA, 4.2 BINARY) and VTP (ascii, inline base64, appended raw); one PLY
with extra properties, aliases, lists to skip and an extra element, and regression inputs of
bugs the fuzzers or their set-up found. scene/: studies/scenes/*.toml.
"""
import math, pathlib, shutil, struct

here = pathlib.Path(__file__).resolve().parent
root = here.parent

def octahedron():
    x = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    f = [(0, 2, 4), (1, 4, 2), (0, 4, 3), (1, 3, 4), (0, 5, 2), (1, 2, 5), (0, 3, 5), (1, 5, 3)]
    return x, f

def icosahedron(level):
    t = (1 + 5 ** 0.5) / 2
    x = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    x = [tuple(c / math.sqrt(sum(d * d for d in p)) for c in p) for p in x]
    for _ in range(level):
        mid, g = {}, []
        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                p = [(x[a][i] + x[b][i]) / 2 for i in range(3)]
                n = math.sqrt(sum(c * c for c in p))
                x.append(tuple(round(c / n, 6) for c in p))
                mid[k] = len(x) - 1
            return mid[k]
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            g += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = g
    return [tuple(round(c, 6) for c in p) for p in x], f

def off(x, f):
    s = "OFF\n# seed\n%d %d %d\n" % (len(x), len(f), len(f) * 3 // 2)
    s += "".join("%r %r %r\n" % p for p in x)
    s += "".join("3 %d %d %d\n" % t for t in f)
    return s.encode()

def ply_header(fmt, nv, nf):
    return ("ply\nformat %s 1.0\ncomment seed\nelement vertex %d\nproperty float x\n"
            "property float y\nproperty float z\nelement face %d\n"
            "property list uchar int vertex_indices\nend_header\n" % (fmt, nv, nf)).encode()

def ply_ascii(x, f):
    return ply_header("ascii", len(x), len(f)) + "".join(
        "%r %r %r\n" % p for p in x).encode() + "".join("3 %d %d %d\n" % t for t in f).encode()

def ply_binary(x, f, order):
    s = ply_header("binary_little_endian" if order == "<" else "binary_big_endian", len(x), len(f))
    for p in x: s += struct.pack(order + "3f", *p)
    for t in f: s += struct.pack(order + "B3i", 3, *t)
    return s

def ply_extras(x, f):
    s = ("ply\nformat binary_big_endian 1.0\nobj_info seed\nelement vertex %d\n"
         "property int8 a\nproperty double x\nproperty float64 y\nproperty float32 z\n"
         "property list uint8 short n\nelement material 1\nproperty uint32 kind\n"
         "element face %d\nproperty list uint16 uint32 vertex_index\nproperty ushort label\n"
         "end_header\n" % (len(x), len(f))).encode()
    for p in x: s += struct.pack(">b2dfBhh", -1, p[0], p[1], p[2], 2, 7, -7)
    s += struct.pack(">I", 4000000000)
    for t in f: s += struct.pack(">H3IH", 3, *t, 60000)
    return s

def obj(x, f, extras):
    s = "# seed\no cell\n" + "".join("v %r %r %r\n" % p for p in x)
    if not extras:
        return (s + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in f)).encode()
    s += "vn 0 0 1\nvt 0.5 0.5\ns off\n"
    n = len(x)
    return (s + "".join("f %d/1/1 %d//1 %d\n" % (t[0] + 1, t[1] + 1, t[2] - n)
                        for t in f)).encode()

def stl_ascii(x, f):
    s = "solid seed\n"
    for t in f:
        s += "facet normal 0 0 0\nouter loop\n" + "".join("vertex %r %r %r\n" % x[i] for i in t)
        s += "endloop\nendfacet\n"
    return (s + "endsolid seed\n").encode()

def stl_binary(x, f, header):
    s = header.ljust(80, b" ") + struct.pack("<I", len(f))
    for t in f:
        s += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *x[i]) for i in t) + b"\0\0"
    return s

def vtk_ascii(x, f, version):
    s = "# vtk DataFile Version %s\nseed\nASCII\nDATASET POLYDATA\nPOINTS %d float\n" % (
        version, len(x))
    s += "".join("%r %r %r\n" % p for p in x)
    if version == "5.1":
        s += "\nMETADATA\nINFORMATION 0\n\nPOLYGONS %d %d\nOFFSETS vtktypeint64\n" % (
            len(f) + 1, 3 * len(f))
        s += " ".join(str(3 * i) for i in range(len(f) + 1)) + "\nCONNECTIVITY vtktypeint64\n"
        s += " ".join("%d %d %d" % t for t in f) + "\n"
    else:
        s += "POLYGONS %d %d\n" % (len(f), 4 * len(f)) + "".join("3 %d %d %d\n" % t for t in f)
    return (s + "POINT_DATA %d\n" % len(x)).encode()

def vtk_binary(x, f):
    s = b"# vtk DataFile Version 4.2\nseed\nBINARY\nDATASET POLYDATA\nPOINTS %d double\n" % len(x)
    for p in x: s += struct.pack(">3d", *p)
    s += b"\nPOLYGONS %d %d\n" % (len(f), 4 * len(f))
    for t in f: s += struct.pack(">4i", 3, *t)
    return s + b"\n"

def vtp(x, f, mode):
    import base64
    pts = struct.pack("<%df" % (3 * len(x)), *[c for p in x for c in p])
    conn = struct.pack("<%dq" % (3 * len(f)), *[i for t in f for i in t])
    offs = struct.pack("<%dq" % len(f), *[3 * (i + 1) for i in range(len(f))])
    head = ('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="0.1" '
            'byte_order="LittleEndian">\n<PolyData>\n<Piece NumberOfPoints="%d" '
            'NumberOfPolys="%d">\n' % (len(x), len(f))).encode()
    arrays = [(b"Points", b'type="Float32" NumberOfComponents="3"', pts, [c for p in x for c in p]),
              (b"Polys", b'type="Int64" Name="connectivity"', conn, [i for t in f for i in t]),
              (b"Polys", b'type="Int64" Name="offsets"', offs, [3 * (i + 1) for i in range(len(f))])]
    body, appended = b"", b""
    for section, attrs, data, values in arrays:
        block = struct.pack("<I", len(data)) + data
        if mode == "ascii":
            text = b'format="ascii">' + " ".join(repr(v) for v in values).encode() + b"</DataArray>"
        elif mode == "binary":
            text = b'format="binary">' + base64.b64encode(block) + b"</DataArray>"
        else:
            text = b'format="appended" offset="%d"/>' % len(appended)
            appended += block
        body += b"<" + section + b"><DataArray " + attrs + b" " + text + b"</" + section + b">\n"
    tail = b"</Piece>\n</PolyData>\n"
    if mode == "appended":
        tail += b'<AppendedData encoding="raw">\n_' + appended + b"\n</AppendedData>\n"
    return head + body + tail + b"</VTKFile>\n"

def main():
    for d in ("off", "ply", "obj", "stl", "vtk", "scene"):
        shutil.rmtree(here / "corpus" / d, ignore_errors=True)
        (here / "corpus" / d).mkdir(parents=True)
    meshes = {"octahedron": octahedron(), "icosahedron": icosahedron(0), "icosphere1": icosahedron(1)}
    for name, (x, f) in meshes.items():
        (here / "corpus/off" / (name + ".off")).write_bytes(off(x, f))
        (here / "corpus/ply" / (name + "_ascii.ply")).write_bytes(ply_ascii(x, f))
        (here / "corpus/ply" / (name + "_le.ply")).write_bytes(ply_binary(x, f, "<"))
        (here / "corpus/ply" / (name + "_be.ply")).write_bytes(ply_binary(x, f, ">"))
        (here / "corpus/obj" / (name + ".obj")).write_bytes(obj(x, f, False))
        (here / "corpus/obj" / (name + "_extras.obj")).write_bytes(obj(x, f, True))
        (here / "corpus/stl" / (name + "_ascii.stl")).write_bytes(stl_ascii(x, f))
        (here / "corpus/stl" / (name + "_binary.stl")).write_bytes(stl_binary(x, f, b"seed"))
        (here / "corpus/vtk" / (name + "_42.vtk")).write_bytes(vtk_ascii(x, f, "4.2"))
        (here / "corpus/vtk" / (name + "_51.vtk")).write_bytes(vtk_ascii(x, f, "5.1"))
        (here / "corpus/vtk" / (name + "_binary.vtk")).write_bytes(vtk_binary(x, f))
        for mode in ("ascii", "binary", "appended"):
            (here / "corpus/vtk" / ("%s_%s.vtp" % (name, mode))).write_bytes(vtp(x, f, mode))
    (here / "corpus/ply/octahedron_extras.ply").write_bytes(ply_extras(*octahedron()))
    (here / "corpus/stl/octahedron_solid_header.stl").write_bytes(
        stl_binary(*octahedron(), b"solid written by a CAD tool"))
    # Regression inputs (docs/validation.md, "Sanitizers and fuzzing"): once a hang.
    (here / "corpus/ply/regression_element_without_properties.ply").write_bytes(
        b"ply\nformat binary_little_endian 1.0\nelement junk 1000000000000000000\n"
        + ply_header("binary_little_endian", 4, 4)[len(b"ply\nformat binary_little_endian 1.0\n"):])
    for scene in sorted((root / "studies/scenes").glob("*.toml")):
        shutil.copy(scene, here / "corpus/scene" / scene.name)

main()
