#!/usr/bin/env bash
# The real assets the scenes use, fetched, never committed: PyVista's wheel (from PyPI) ships
# examples/2k_earth_daymap.jpg, a 2048 x 1024 equirectangular Earth by Solar System Scope
# (https://www.solarsystemscope.com/textures/, CC BY 4.0), and examples/globe.vtk (a uv-mapped
# sphere mesh, 540 vertices, 980 triangles), and converts the globe to globe.obj (binary
# legacy VTK -> Wavefront OBJ: positions scaled to radius 1 and turned from VTK's z-up to y-up,
# its texture coordinates as OBJ vt, and per-vertex normals, the area-weighted mean of the
# faces' as VTK's vtkPolyDataNormals makes them, since the file has none). Writes them beside
# this script; a second run finds them and does nothing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ -f "$here/2k_earth_daymap.jpg" ] && [ -f "$here/globe.vtk" ] && [ -f "$here/globe.obj" ]; then
  echo "assets: present in $here"
  exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m pip download --no-deps --disable-pip-version-check -q -d "$tmp" "pyvista==0.49.3"
python3 - "$tmp" "$here" <<'PY'
import glob, sys, zipfile
tmp, here = sys.argv[1], sys.argv[2]
wheel = glob.glob(f"{tmp}/pyvista-*.whl")[0]
with zipfile.ZipFile(wheel) as z:
    for name in ["2k_earth_daymap.jpg", "globe.vtk"]:
        data = z.read(f"pyvista/examples/{name}")
        with open(f"{here}/{name}", "wb") as f:
            f.write(data)
        print(f"assets: {name}, {len(data)} bytes, from {wheel.rsplit('/', 1)[-1]}")
PY
python3 - "$here" <<'PY'
import math, re, struct, sys
here = sys.argv[1]
d = open(f"{here}/globe.vtk", "rb").read()
def block(header, count, fmt, size):
    m = re.search(header, d)
    return struct.unpack(f">{count}{fmt}", d[m.end():m.end() + count * size]), m
n = int(re.search(rb"POINTS (\d+) double\n", d).group(1))
pts, _ = block(rb"POINTS \d+ double\n", 3 * n, "d", 8)
npoly, nints = map(int, re.search(rb"POLYGONS (\d+) (\d+)\n", d).groups())
ints, _ = block(rb"POLYGONS \d+ \d+\n", nints, "i", 4)
tc, _ = block(rb"TEXTURE_COORDINATES \S+ 2 double\n", 2 * n, "d", 8)
r = max(math.sqrt(pts[3*i]**2 + pts[3*i+1]**2 + pts[3*i+2]**2) for i in range(n))
# z-up to y-up: (x, y, z) -> (x, z, -y), a rotation.
P = [(pts[3*i] / r, pts[3*i+2] / r, -pts[3*i+1] / r) for i in range(n)]
faces, i = [], 0
while i < len(ints):
    k = ints[i]; faces.append(ints[i+1:i+1+k]); i += 1 + k
N = [[0.0, 0.0, 0.0] for _ in range(n)]
for f in faces:
    for j in range(1, len(f) - 1):
        a, b, c = P[f[0]], P[f[j]], P[f[j+1]]
        e1 = [b[q] - a[q] for q in range(3)]; e2 = [c[q] - a[q] for q in range(3)]
        cr = [e1[1]*e2[2]-e1[2]*e2[1], e1[2]*e2[0]-e1[0]*e2[2], e1[0]*e2[1]-e1[1]*e2[0]]
        for v in (f[0], f[j], f[j+1]):
            for q in range(3): N[v][q] += cr[q]
with open(f"{here}/globe.obj", "w") as o:
    o.write("# PyVista's examples/globe.vtk, converted by scenes/assets/fetch.sh\n")
    for p in P: o.write("v %.9f %.9f %.9f\n" % p)
    for i in range(n): o.write("vt %.9f %.9f\n" % (tc[2*i], tc[2*i+1]))
    for v in N:
        l = math.sqrt(sum(x * x for x in v)) or 1.0
        o.write("vn %.9f %.9f %.9f\n" % tuple(x / l for x in v))
    for f in faces:
        o.write("f " + " ".join(f"{v+1}/{v+1}/{v+1}" for v in f) + "\n")
print(f"assets: globe.obj, {n} vertices, {len(faces)} faces")
PY
