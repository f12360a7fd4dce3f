#!/usr/bin/env python3
"""Writes the corpus of bad input files (tests/corpus/*) and EXPECTED.tsv.

Each file is a small mesh with one defect; EXPECTED.tsv gives, for each, a phrase that the
error message must contain beyond the file's path (so never a part of the file's name). The files are committed; this script documents how they were
made and remakes them (`python3 tests/corpus/make.py`). It uses only the standard library.
"""
import gzip
import os
import random
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
TETRA_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TETRA_F = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]
expected = []


def write(name, data, reason):
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    expected.append((name, reason))


def off(vs, fs, extra=""):
    s = "OFF\n%d %d 0\n" % (len(vs), len(fs))
    s += "".join("%s %s %s\n" % tuple(v) for v in vs)
    s += "".join("%d %s\n" % (len(f), " ".join(map(str, f))) for f in fs)
    return s + extra


def ply_ascii(vs, fs, nv=None, nf=None):
    s = "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % (
        len(vs) if nv is None else nv)
    s += "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(fs) if nf is None else nf)
    s += "".join("%s %s %s\n" % tuple(v) for v in vs)
    s += "".join("%d %s\n" % (len(f), " ".join(map(str, f))) for f in fs)
    return s


def ply_binary(vs, fs):
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n") % (len(vs), len(fs))
    body = b"".join(struct.pack("<3f", *v) for v in vs)
    body += b"".join(struct.pack("<B", len(f)) + struct.pack("<%di" % len(f), *f) for f in fs)
    return head.encode() + body


# Two tetrahedra sharing the edge (0, 1): that edge has four faces.
TWO_V = TETRA_V + [(0.5, -1, 0.2), (0.5, -0.5, -1)]
EDGE_F = TETRA_F + [(0, 4, 1), (0, 1, 5), (1, 4, 5), (0, 5, 4)]
# Two tetrahedra sharing only vertex 0.
BOW_V = TETRA_V + [(-1, 0, 0), (0, -1, 0), (0, 0, -1)]
BOW_F = TETRA_F + [(0, 4, 5), (0, 6, 4), (4, 6, 5), (0, 5, 6)]
# A Moebius band: a strip of 8 quads whose ends are glued with a half twist.
import math
MOB_V, MOB_F = [], []
n = 8
for i in range(n):
    a = 2 * math.pi * i / n
    for s in (-0.3, 0.3):
        w = s * math.cos(a / 2)
        MOB_V.append((round((2 + w) * math.cos(a), 4), round((2 + w) * math.sin(a), 4), round(s * math.sin(a / 2), 4)))
for i in range(n):
    a0, a1 = 2 * i, 2 * i + 1
    if i + 1 < n:
        b0, b1 = 2 * (i + 1), 2 * (i + 1) + 1
    else:
        b0, b1 = 1, 0  # the half twist
    MOB_F += [(a0, b0, b1), (a0, b1, a1)]
# The 6-vertex real projective plane: closed and non-orientable.
RP2_V = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0.2, 0), (0.1, -1, 0.3), (0.2, 0.3, -1)]
RP2_F = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5), (0, 5, 1),
         (1, 2, 4), (2, 3, 5), (3, 4, 1), (4, 5, 2), (5, 1, 3)]

full = ply_binary(TETRA_V, TETRA_F)
write("truncated_binary.ply", full[:-7], "ends")
write("lying_header_counts.ply", ply_ascii(TETRA_V, TETRA_F, nv=8), "ends")
write("nan_coordinate.ply", ply_ascii([(0, 0, "nan")] + TETRA_V[1:], TETRA_F), "finite")
write("inf_coordinate.off", off([("inf", 0, 0)] + TETRA_V[1:], TETRA_F), "finite")
write("face_index_out_of_range.ply", ply_ascii(TETRA_V, TETRA_F[:3] + [(0, 3, 9)]), "out of range")
write("negative_face_list.off", off(TETRA_V, TETRA_F).replace("3 0 3 2", "-3 0 3 2"), "at least 3 corners")
write("zero_length_face.ply", ply_ascii(TETRA_V, TETRA_F[:3] + [()]), "at least 3")
write("non_manifold_edge.off", off(TWO_V, EDGE_F), "non-manifold edge")
write("bowtie_vertex.off", off(BOW_V, BOW_F), "non-manifold vertex")
write("moebius_band.off", off(MOB_V, MOB_F), "not orientable")
write("projective_plane.off", off(RP2_V, RP2_F), "not orientable")
write("empty.ply", b"", "the file is empty")
rng = random.Random(7)
write("random_bytes.bin", bytes(rng.randrange(256) for _ in range(4096)), "not a PLY, OFF, OBJ or STL")
write("unsupported_property_type.ply",
      ply_ascii(TETRA_V, TETRA_F).replace("property float x", "property float128 x"), "float128")
write("huge_declared_count.ply",
      ply_binary(TETRA_V, TETRA_F).replace(b"element vertex 4", b"element vertex 4000000000"), "ends")
write("huge_declared_count_ascii.ply", ply_ascii(TETRA_V, TETRA_F, nv=4000000000), "ends")
write("obj_index_zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 0 2 1\n", "start at 1")
write("obj_index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 7\n", "out of range")
write("obj_bad_number.obj", "v 0 0 0\nv 1 zero 0\n", "not a number")
stl = b"\0" * 80 + struct.pack("<I", 4) + b"".join(
    struct.pack("<12fH", 0, 0, 0, *TETRA_V[f[0]], *TETRA_V[f[1]], *TETRA_V[f[2]], 0) for f in TETRA_F)
write("truncated_binary.stl", stl[:-20], "ends inside triangle 3")
write("ascii_stl_short_facet.stl",
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid t\n",
      "needs 3 vertices")
write("not_gzip.ply.gz", b"\x1f\x8b\x08\x00" + bytes(rng.randrange(256) for _ in range(64)), "not valid gzip data")
write("truncated.off.gz", gzip.compress(off(TETRA_V, TETRA_F).encode(), mtime=0)[:-12], "not valid gzip data")

with open(os.path.join(HERE, "EXPECTED.tsv"), "w") as f:
    f.write("# file\tphrase the error message must contain (exit code 2, no output file)\n")
    for name, reason in expected:
        f.write("%s\t%s\n" % (name, reason))
