"""Mip chains and cube backward passes from Python: the CLI (the Rust library) bit for bit for
the lookups by lod and by screen derivatives, the chain's levels, the prefiltered environment
and the cube backward pass; the mip backward pass against the 2D one of its level; the cube
texel gradient against the lookup's linearity (an f64 sum); the GPU bit for bit."""

import pathlib
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_cube import faces_and_dirs, save_faces
from test_sample import gpu_or_skip, rng_texture, rng_uv, run_cli


def differ(a, b):
    return int((np.asarray(a).view(np.uint32) != np.asarray(b).view(np.uint32)).sum())


def mip_inputs(n=20000, seed=21):
    rng = np.random.default_rng(seed)
    img = rng_texture(24, 40, 4, seed=seed)
    uv = rng_uv(n, seed=seed)
    uv[:4] = [[np.nan, 0.5], [1e7, -1e-9], [0, 0], [1, 1]]
    lod = (rng.random((n, 1), dtype=np.float32) * 7 - 1).astype(np.float32)
    lod[:3, 0] = [np.nan, -1e-9, 1e7]
    grads = (rng.standard_normal((n, 4)) * 0.05).astype(np.float32)
    grads[:3] = [[0, 0, 0, 0], [np.nan, 0, 0, 0], [1e7, 0, 0, 1e-9]]
    return img, uv, lod, grads


@pytest.mark.parametrize("form", ["lod", "grads"])
def test_mip_lookup_bit_for_bit_with_the_rust_library(form):
    img, uv, lod, grads = mip_inputs()
    extra = {"lod": ["--mip-filter", "nearest"], "grads": ["--max-aniso", "4", "--lod-bias", "-0.5"]}[form]
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", img)
        np.save(d / "q.npy", uv)
        np.save(d / "f.npy", lod if form == "lod" else grads)
        run_cli("sample", "--texture", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--out", str(d / "o.npy"), "--backend", "cpu", "--wrap", "mirror", "--mipmap",
                f"--{form}", str(d / "f.npy"), *extra)
        want = np.load(d / "o.npy")
    b = ts.backend("cpu")
    chain = b.mipmap(b.texture2d(img))
    assert chain.levels == 6  # 40 x 24 down to 1 x 1
    if form == "lod":
        got = b.sample(chain, uv, wrap="mirror", lod=lod[:, 0], mip_filter="nearest")
    else:
        got = b.sample(chain, uv, wrap="mirror", grads=grads, max_aniso=4, lod_bias=-0.5)
    n = differ(got, want)
    print(f"mip lookup by {form}: {n} of {got.size} floats differ from the CLI's")
    assert n == 0


def test_levels_are_the_clis_mip_chain_and_the_level_backward_is_the_2d_one():
    img, uv, _, _ = mip_inputs(n=3000)
    b = ts.backend("cpu")
    chain = b.mipmap(b.texture2d(img))
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", img)
        run_cli("mipmap", "--texture", str(d / "t.npy"), "--out-dir", str(d / "m"), "--backend", "cpu")
        levels = [np.load(d / "m" / f"level_{k}.npy") for k in range(chain.levels)]
    g = np.random.default_rng(5).standard_normal((len(uv), 4)).astype(np.float32)
    worst = 0
    for k, level in enumerate(levels):
        h, w = level.shape[:2]
        # Every texel center of level k, read at lod k with nearest filters: the level itself.
        y, x = np.mgrid[0:h, 0:w]
        centers = np.stack([(x + 0.5) / w, (y + 0.5) / h], -1).reshape(-1, 2).astype(np.float32)
        got = b.sample(chain, centers, filter="nearest", lod=float(k), mip_filter="nearest")
        worst = max(worst, differ(got, level.reshape(-1, 4)))
        # At a whole lod the mip backward pass hands everything to level k: the 2D pass's bits.
        grads = b.backward(chain, uv, g, lod=float(k))
        want = b.backward(b.texture2d(level), uv, g)
        assert all(not grads[j].any() for j in range(chain.levels) if j != k)
        worst = max(worst, differ(grads[k], want))
    print(f"levels vs the CLI's chain, level backward vs 2D backward: {worst} floats differ")
    assert worst == 0


def test_mip_backward_between_levels_hands_each_level_its_share():
    img, uv, _, _ = mip_inputs(n=2000)
    uv = uv[4:]  # finite queries: every weight lands on a texel (no border share)
    b = ts.backend("cpu")
    chain = b.mipmap(b.texture2d(img))
    g = np.ones((len(uv), 4), np.float32)
    levels, dq = b.backward(chain, uv, g, lod=1.25, coords=True)
    sums = [float(lv.astype(np.float64).sum()) / (4 * len(uv)) for lv in levels]
    print("share of each level at lod 1.25:", [round(s, 7) for s in sums], "dq", dq.shape)
    # Linear between levels 1 and 2 at t = 0.25; the sums are fixed-point roundings (2^-shift
    # a tap, far below 1e-6 of the total).
    assert abs(sums[1] - 0.75) < 1e-6 and abs(sums[2] - 0.25) < 1e-6
    assert sum(sums) == pytest.approx(1.0, abs=1e-6) and dq.shape == (len(uv), 2)


@pytest.mark.parametrize("seamless", [False, True])
def test_cube_backward_bit_for_bit_with_the_rust_library(seamless):
    faces, dirs = faces_and_dirs(seed=12, n=5000)
    g = np.random.default_rng(6).standard_normal((len(dirs), 4)).astype(np.float32)
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        names = save_faces(d, faces)
        np.save(d / "q.npy", dirs)
        np.save(d / "g.npy", g)
        run_cli("backward", "--faces", names, "--queries", str(d / "q.npy"),
                "--grad-out", str(d / "g.npy"), "--out-texture", str(d / "dt.npy"),
                "--out-queries", str(d / "dq.npy"), "--backend", "cpu",
                *(["--seamless"] if seamless else []))
        want_t, want_q = np.load(d / "dt.npy"), np.load(d / "dq.npy")
    b = ts.backend("cpu")
    dt, dq = b.backward(b.cube(faces), dirs, g, seamless=seamless, coords=True)
    n = differ(dt, want_t) + differ(dq, want_q)
    print(f"cube backward seamless={seamless}: {n} of {dt.size + dq.size} floats differ from the CLI's")
    assert dt.shape == (6, 8, 8, 4) and n == 0


def test_cube_texel_gradient_is_the_lookups_linear_map():
    # A lookup is linear in the texels: sum(G * delta) = sum(g * sample(delta)) for any faces
    # delta. Left side from our backward pass, right side from our forward pass, both summed in
    # f64; the tolerance: f32 rounding of each lookup (~6e-8 of each term) and the fixed-point
    # grid of the gradient (2^-shift a tap), 1e-7 of the sums' scale.
    faces, dirs = faces_and_dirs(seed=13, n=4000)
    rng = np.random.default_rng(7)
    g = rng.standard_normal((len(dirs), 4)).astype(np.float32)
    b = ts.backend("cpu")
    for seamless in (False, True):
        dt = b.backward(b.cube(faces), dirs, g, seamless=seamless)
        worst = 0.0
        for trial in range(3):
            delta = rng.standard_normal(faces.shape).astype(np.float32)
            lhs = float((dt.astype(np.float64) * delta).sum())
            rhs = float((g.astype(np.float64) * b.sample(b.cube(delta), dirs, seamless=seamless)).sum())
            scale = float(np.abs(g).sum())
            worst = max(worst, abs(lhs - rhs) / scale)
        print(f"cube seamless={seamless}: |sum(G delta) - sum(g lookup(delta))| / sum|g| <= {worst:.2e}")
        assert worst < 1e-7


def test_prefiltered_roughness_bit_for_bit_with_the_rust_library():
    faces, dirs = faces_and_dirs(seed=14, n=5000)
    rough = np.random.default_rng(8).random((len(dirs), 1), dtype=np.float32)
    rough[:3, 0] = [np.nan, -1.0, 2.0]
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        names = save_faces(d, faces)
        np.save(d / "q.npy", dirs)
        np.save(d / "r.npy", rough)
        run_cli("cube", "--faces", names, "--dirs", str(d / "q.npy"), "--out", str(d / "o.npy"),
                "--mipmap", "--roughness", str(d / "r.npy"), "--seamless", "--backend", "cpu")
        want = np.load(d / "o.npy")
    b = ts.backend("cpu")
    env = b.prefilter(b.cube(faces))
    got = b.sample(env, dirs, roughness=rough[:, 0], seamless=True)
    n = differ(got, want)
    print(f"roughness lookup: {n} of {got.size} floats differ from the CLI's ({env.levels} levels)")
    assert n == 0


def test_gpu_equals_cpu_for_mips_and_cube_gradients():
    g = gpu_or_skip()
    c = ts.backend("cpu")
    img, uv, lod, grads = mip_inputs(n=5000)
    faces, dirs = faces_and_dirs(seed=15, n=5000)
    up = np.random.default_rng(9).standard_normal((5000, 4)).astype(np.float32)
    worst = 0
    cc, gc = c.mipmap(c.texture2d(img)), g.mipmap(g.texture2d(img))
    for kw in ({"lod": lod[:, 0]}, {"grads": grads, "max_aniso": 8}):
        worst = max(worst, differ(c.sample(cc, uv, **kw), g.sample(gc, uv, **kw)))
        a, b = c.backward(cc, uv, up, coords=True, **kw), g.backward(gc, uv, up, coords=True, **kw)
        worst = max(worst, sum(differ(x, y) for x, y in zip(a[0], b[0])), differ(a[1], b[1]))
    cf, gf = c.cube(faces), g.cube(faces)
    a, b = c.backward(cf, dirs, up, seamless=True, coords=True), g.backward(gf, dirs, up, seamless=True, coords=True)
    worst = max(worst, differ(a[0], b[0]), differ(a[1], b[1]))
    cm, gm = c.mipmap(cf), g.mipmap(gf)
    lods = lod[:, 0]
    worst = max(worst, differ(c.sample(cm, dirs, lod=lods), g.sample(gm, dirs, lod=lods)))
    a, b = c.backward(cm, dirs, up, lod=lods), g.backward(gm, dirs, up, lod=lods)
    worst = max(worst, sum(differ(x, y) for x, y in zip(a, b)))
    ce, ge = c.prefilter(cf), g.prefilter(gf)
    r = np.random.default_rng(3).random(5000, dtype=np.float32)
    worst = max(worst, differ(c.sample(ce, dirs, roughness=r), g.sample(ge, dirs, roughness=r)))
    print(f"mips and cube gradients: {worst} floats differ between cpu and gpu")
    assert worst == 0
    with pytest.raises(ValueError, match="backend"):  # a chain belongs to its backend
        g.sample(cc, uv, lod=0.0)


def test_mip_errors():
    img, uv, lod, grads = mip_inputs(n=10)
    b = ts.backend("cpu")
    t = b.texture2d(img)
    chain = b.mipmap(t)
    cube = b.cube(faces_and_dirs(n=10)[0])
    dirs = np.ones((10, 3), np.float32)
    with pytest.raises(ValueError, match="mip chains"):
        b.sample(t, uv, lod=1.0)
    with pytest.raises(ValueError, match="exactly one"):
        b.sample(chain, uv)
    with pytest.raises(ValueError, match="exactly one"):
        b.sample(chain, uv, lod=1.0, grads=grads)
    with pytest.raises(ValueError, match="rows"):
        b.sample(chain, uv, lod=lod[:5, 0])
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        b.sample(chain, uv, grads=grads[:, :2])
    with pytest.raises(ValueError, match="roughness"):
        b.sample(chain, uv, roughness=0.5)
    with pytest.raises(ValueError):
        b.sample(chain, uv, lod=1.0, max_aniso=17)
    with pytest.raises(ValueError, match="2D mip chains"):
        b.sample(b.mipmap(cube), dirs, grads=grads)
    with pytest.raises(ValueError, match="lod="):
        b.backward(b.prefilter(cube), dirs, np.ones((10, 4), np.float32))
    with pytest.raises(TypeError):  # backward has no roughness=: pass lod = roughness * (levels - 1)
        b.backward(b.prefilter(cube), dirs, np.ones((10, 4), np.float32), roughness=0.5)
    with pytest.raises(ValueError, match="mipmap takes"):
        b.mipmap(b.texture3d(np.zeros((2, 2, 2, 4), np.float32)))
    with pytest.raises(TypeError):
        b.prefilter(t)
