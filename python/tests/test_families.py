"""Sphere maps, mirrors, procedurals, bakes and barycentrics from Python: the CLI (the Rust
library) bit for bit, the sphere-map formula in f64, mirrors against reflect-then-look-up, a
bake against the procedural at its texel centers, and the GPU bit for bit."""

import pathlib
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_cube import faces_and_dirs
from test_sample import gpu_or_skip, rng_texture, run_cli


def differ(a, b):
    return int((np.asarray(a, np.float32).view(np.uint32) != np.asarray(b, np.float32).view(np.uint32)).sum())


def normals_and_views(n=5000, seed=31):
    rng = np.random.default_rng(seed)
    nrm = rng.standard_normal((n, 3)).astype(np.float32)
    views = rng.standard_normal((n, 3)).astype(np.float32)
    nrm[:4] = [[0, 0, 0], [np.nan, 0, 1], [1e-30, 0, 0], [0, 0, 1e30]]
    views[:2] = [[0, 0, -1], [0, 0, 0]]
    return nrm, views


def test_sphere_uv_is_the_formula():
    # Parallel view: uv = ((1 + nx)/2, (1 + ny)/2) of the unit normal; view-dependent: OpenGL's
    # r = v - 2 (n.v) n, m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), uv = r.xy/m + 1/2. In f64 here;
    # ours normalizes in f32: 4e-7 covers a few roundings of values <= 1 in the parallel form;
    # the view form divides r by m, both carrying a few f32 roundings (n and v normalized, a
    # dot product, a square root: ~8 ulps of values <= 2, 1e-6), so its bound is 1e-6 / m
    # (rows with |rz + 1| < 1e-3, where m nears 0, are left out).
    nrm, views = normals_and_views()
    nrm, views = nrm[4:], views[4:]
    b = ts.backend("cpu")
    n64 = nrm.astype(np.float64) / np.linalg.norm(nrm.astype(np.float64), axis=1, keepdims=True)
    got = b.sphere_uv(nrm)
    want = np.clip((1 + n64[:, :2]) / 2, 0, 1)
    d1 = float(np.abs(got - want).max())
    v64 = views.astype(np.float64) / np.linalg.norm(views.astype(np.float64), axis=1, keepdims=True)
    r = v64 - 2 * (n64 * v64).sum(1, keepdims=True) * n64
    m = 2 * np.sqrt(r[:, 0] ** 2 + r[:, 1] ** 2 + (r[:, 2] + 1) ** 2)
    keep = np.abs(r[:, 2] + 1) > 1e-3
    want_v = np.clip(r[:, :2] / m[:, None] + 0.5, 0, 1)
    err = np.abs(b.sphere_uv(nrm, views) - want_v).max(1)
    d2 = float((err * m)[keep].max())
    print(f"sphere uv vs f64: parallel <= {d1:.2e}, view-dependent error * m <= {d2:.2e} "
          f"(largest error {float(err[keep].max()):.2e}, {keep.sum()} rows)")
    assert d1 <= 4e-7 and d2 <= 1e-6


@pytest.mark.parametrize("view", [False, True])
def test_sphere_map_bit_for_bit_with_the_rust_library(view):
    img = rng_texture(32, 32, 4, seed=7)
    nrm, views = normals_and_views()
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", img)
        np.save(d / "n.npy", nrm)
        np.save(d / "v.npy", views)
        run_cli("spheremap", "--texture", str(d / "t.npy"), "--normals", str(d / "n.npy"),
                *(["--view", str(d / "v.npy")] if view else []), "--out", str(d / "o.npy"),
                "--backend", "cpu")
        want = np.load(d / "o.npy")
    b = ts.backend("cpu")
    got = b.sphere_map(b.texture2d(img), nrm, views if view else None)
    n = differ(got, want)
    print(f"sphere map (views={view}): {n} of {got.size} floats differ from the CLI's")
    assert n == 0


@pytest.mark.parametrize("kind,extra", [("stripes", {"along": "y"}), ("checker", {}), ("noise", {"seed": 7})])
def test_procedural_bit_for_bit_with_the_rust_library(kind, extra):
    rng = np.random.default_rng(32)
    pts = rng.uniform(-3, 3, (20000, 3)).astype(np.float32)
    pts[:4] = [[np.nan, 0, 0], [1e7, 0, 0], [-1e-9, 0, 0], [0, 0, 0]]
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "q.npy", pts)
        args = ["procedural", "--kind", kind, "--omega", "7.5", "--queries", str(d / "q.npy"),
                "--out", str(d / "o.npy"), "--backend", "cpu"]
        if "along" in extra:
            args += ["--axis", extra["along"]]
        if "seed" in extra:
            args += ["--seed", str(extra["seed"])]
        run_cli(*args)
        want = np.load(d / "o.npy")
    got = ts.backend("cpu").procedural(kind, pts, frequency=7.5, **extra)
    n = differ(got, want)
    print(f"procedural {kind}: {n} of {got.size} floats differ from the CLI's")
    assert n == 0


def test_bake_holds_the_procedural_at_its_texel_centers():
    b = ts.backend("cpu")
    size, lo, hi = (8, 4, 2), (-1.0, 0.0, 2.0), (1.0, 1.0, 3.0)
    vol = b.bake("checker", size, (lo, hi), frequency=3.0, format="rgba32float")
    assert (vol.width, vol.height, vol.depth) == size
    k, j, i = np.mgrid[0:size[2], 0:size[1], 0:size[0]]
    uvw = np.stack([(i + 0.5) / size[0], (j + 0.5) / size[1], (k + 0.5) / size[2]], -1).reshape(-1, 3)
    pts = np.asarray(lo, np.float32) + uvw.astype(np.float32) * (np.asarray(hi, np.float32) - np.asarray(lo, np.float32))
    got = b.sample(vol, uvw.astype(np.float32), filter="nearest")
    want = b.procedural("checker", pts.astype(np.float32), frequency=3.0)
    n = differ(got, want)
    print(f"bake: {n} of {got.size} floats differ from the procedural at texel centers")
    assert n == 0


def triangles_and_queries(seed=33, m=6, n=5000):
    rng = np.random.default_rng(seed)
    tris = np.zeros((m, 3, 6), np.float32)
    tris[..., :2] = rng.uniform(-1, 1, (m, 3, 2))
    tris[..., 2] = 0.5
    tris[..., 3] = rng.uniform(0.5, 3, (m, 3))
    tris[..., :2] *= tris[..., 3:4]
    tris[..., 4:] = rng.random((m, 3, 2))
    tris[1, :, 3] = [1, -1, 1]  # a vertex behind the eye
    tris[2, 1] = tris[2, 0]     # degenerate
    q = np.zeros((n, 3), np.float32)
    q[:, :2] = rng.uniform(0, 64, (n, 2))
    q[:, 2] = rng.integers(0, m + 1, n)  # m: no such triangle
    q[:2] = [[np.nan, 0, 0], [1, 1, 0.5]]
    return tris, q


@pytest.mark.parametrize("affine", [False, True])
def test_barycentric_bit_for_bit_with_the_rust_library(affine):
    tris, q = triangles_and_queries()
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", tris)
        np.save(d / "q.npy", q)
        run_cli("barycentric", "--triangles", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--viewport", "64,64", "--out", str(d / "o.npy"), "--backend", "cpu",
                *(["--affine"] if affine else []))
        want = np.load(d / "o.npy")
    w, uv, status = ts.backend("cpu").barycentric(tris, q, (64, 64), affine=affine)
    n = differ(w, want[:, :3]) + differ(uv, want[:, 3:5])
    n += int((status != want[:, 6].astype(np.uint8)).sum())
    print(f"barycentric (affine={affine}): {n} values differ from the CLI's; statuses "
          f"{np.bincount(status, minlength=6).tolist()}")
    assert n == 0 and set(np.unique(status)) >= {0, 1, 2, 3, 4, 5}


def test_mirror_is_reflect_then_look_up():
    # r = v - 2 (n.v) n with n normalized, in numpy f32 against ours: the directions may differ
    # by an ulp or two, and a linear cube lookup moves by <= S / |ma| times that: 1e-5 covers
    # it for 8 x 8 faces.
    faces, _ = faces_and_dirs(seed=34)
    nrm, views = normals_and_views(seed=35)
    nrm, views = nrm[4:], views[4:]
    b = ts.backend("cpu")
    cube = b.cube(faces)
    got = b.mirror(cube, nrm, views)
    n = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    r = (views - 2 * (n * views).sum(1, keepdims=True) * n).astype(np.float32)
    worst = float(np.abs(got - b.sample(cube, r)).max())
    print(f"mirror vs reflect + lookup: <= {worst:.2e}")
    assert worst <= 1e-5


def test_gpu_equals_cpu_for_the_families():
    g, c = gpu_or_skip(), ts.backend("cpu")
    nrm, views = normals_and_views()
    img = rng_texture(32, 32, 4, seed=7)
    faces, _ = faces_and_dirs(seed=36)
    tris, q = triangles_and_queries()
    pts = np.random.default_rng(37).uniform(-3, 3, (5000, 3)).astype(np.float32)
    worst = differ(c.sphere_uv(nrm, views), g.sphere_uv(nrm, views))
    worst += differ(c.sphere_map(c.texture2d(img), nrm, views), g.sphere_map(g.texture2d(img), nrm, views))
    worst += differ(c.mirror(c.cube(faces), nrm, views, seamless=True), g.mirror(g.cube(faces), nrm, views, seamless=True))
    for kind in ("stripes", "checker"):
        worst += differ(c.procedural(kind, pts, frequency=5.0, along=(1, 2, 3)),
                        g.procedural(kind, pts, frequency=5.0, along=(1, 2, 3)))
    # Noise: the same lattice cells and fractions everywhere, but its smoothstep blend may round
    # differently on a device (documented in src/procedural.rs): 2^-22 of values <= 1.
    a, bb = c.procedural("noise", pts, frequency=5.0), g.procedural("noise", pts, frequency=5.0)
    noise = float(np.abs(a - bb).max())
    print(f"noise: cpu and gpu differ by <= {noise:.2e} in {int((a != bb).any(1).sum())} of {len(pts)} points")
    assert noise <= 2.0 ** -22
    a, bb = c.barycentric(tris, q, (64, 64)), g.barycentric(tris, q, (64, 64))
    worst += differ(a[0], bb[0]) + differ(a[1], bb[1]) + int((a[2] != bb[2]).sum())
    print(f"families: {worst} values differ between cpu and gpu")
    assert worst == 0


def test_family_errors():
    b = ts.backend("cpu")
    with pytest.raises(ValueError, match="procedural kind"):
        b.procedural("waves", np.zeros((3, 3), np.float32), frequency=1.0)
    with pytest.raises(ValueError):
        b.procedural("stripes", np.zeros((3, 3), np.float32), frequency=0.0)
    with pytest.raises(ValueError, match="along"):
        b.procedural("stripes", np.zeros((3, 3), np.float32), frequency=1.0, along=5)
    with pytest.raises(ValueError, match="views has"):
        b.sphere_uv(np.ones((3, 3), np.float32), np.ones((2, 3), np.float32))
    with pytest.raises(ValueError, match=r"\(M, 3, 6\)"):
        b.barycentric(np.zeros((2, 3, 5), np.float32), np.zeros((1, 3), np.float32), (8, 8))
    with pytest.raises(ValueError):
        b.bake("checker", (0, 4, 4), ((0, 0, 0), (1, 1, 1)), frequency=1.0)


def test_latlong_bit_for_bit_with_the_rust_library_and_gpu():
    rng = np.random.default_rng(51)
    pano = rng.random((32, 64, 4), dtype=np.float32)
    dirs = rng.standard_normal((20000, 3)).astype(np.float32)
    dirs[:6] = [[0, 0, 0], [np.nan, 1, 0], [-1, 0, 0], [-1, 0, -0.0], [0, 1, 0], [1e-7, -1, 1e-7]]
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "p.npy", pano)
        np.save(d / "d.npy", dirs)
        run_cli("latlong", "--texture", str(d / "p.npy"), "--dirs", str(d / "d.npy"),
                "--out", str(d / "o.npy"), "--backend", "cpu")
        want = np.load(d / "o.npy")
    c = ts.backend("cpu")
    got = c.latlong(c.texture2d(pano), dirs)
    n = differ(got, want)
    print(f"latlong: {n} of {got.size} floats differ from the CLI's")
    assert n == 0 and np.array_equal(got[:2], np.zeros((2, 4), np.float32))
    chain = c.mipmap(c.texture2d(pano))
    same = differ(c.latlong(chain, dirs, spreads=0.0), got)
    print(f"latlong mip at spread 0 vs the plain lookup: {same} floats differ")
    assert same == 0
    g = gpu_or_skip()
    spreads = rng.random(20000, dtype=np.float32) * 0.1
    m = differ(g.latlong(g.texture2d(pano), dirs), got)
    m += differ(g.latlong(g.mipmap(g.texture2d(pano)), dirs, spreads=spreads, max_aniso=8),
                c.latlong(chain, dirs, spreads=spreads, max_aniso=8))
    print(f"latlong: {m} floats differ between cpu and gpu (plain and mip-mapped)")
    assert m == 0
    with pytest.raises(ValueError, match="spreads"):
        c.latlong(chain, dirs)
    with pytest.raises(ValueError, match="mip chain"):
        c.latlong(c.texture2d(pano), dirs, spreads=0.1)
