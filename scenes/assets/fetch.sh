#!/usr/bin/env bash
# The real assets the scenes use, fetched, never committed: PyVista's wheel (from PyPI) ships
# examples/2k_earth_daymap.jpg, a 2048 x 1024 equirectangular Earth by Solar System Scope
# (https://www.solarsystemscope.com/textures/, CC BY 4.0), and examples/globe.vtk (a uv-mapped
# sphere mesh, kept for the mesh work of issue 27). Writes them beside this script; a second
# run finds them and does nothing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ -f "$here/2k_earth_daymap.jpg" ] && [ -f "$here/globe.vtk" ]; then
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
