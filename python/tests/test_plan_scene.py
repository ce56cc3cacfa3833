"""The planner and scenes from Python: the plan table's errors equal the CLI's for the same
texture and queries, a plan applied samples what `texsample sample --plan` does bit for bit,
JSON round trips; shipped scenes render to the CLI's PNG byte for byte, on both backends; a
planned render stays within its budget."""

import json
import pathlib
import struct
import tempfile
import zlib

import numpy as np
import pytest

import texsample as ts
from test_sample import CLI, gpu_or_skip, rng_uv, run_cli

SCENES = pathlib.Path(__file__).resolve().parents[2] / "scenes"


def read_png(path):
    """An 8-bit RGB or RGBA PNG (non-interlaced, any row filter) as (H, W, C) uint8."""
    data = pathlib.Path(path).read_bytes()
    at, idat, ihdr = 8, b"", None
    while at < len(data):
        n, tag = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + n]
        if tag == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif tag == b"IDAT":
            idat += body
        at += 12 + n
    w, h, depth, color, _, _, interlace = ihdr
    assert depth == 8 and color in (2, 6) and interlace == 0, ihdr
    c = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * c
    out = np.zeros((h, stride), np.int32)
    prev = np.zeros(stride, np.int32)
    for y in range(h):
        f = raw[y * (stride + 1)]
        row = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, np.int32)
        for i in range(stride):
            a = cur[i - c] if i >= c else 0
            b, d = prev[i], prev[i - c] if i >= c else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - d), abs(a - d), abs(a + b - 2 * d)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else d)
            cur[i] = (row[i] + p) & 255
        out[y], prev = cur, cur
    return out.reshape(h, w, c).astype(np.uint8)


def to_8bit(img):
    """The scene renderer's PNG encoding: each linear value's nearest sRGB code (through
    ts.srgb_encode, the library's), checked here against the transfer function in float64."""
    got = ts.srgb_encode(np.ascontiguousarray(img, dtype=np.float32))
    table = ts.srgb_decode(np.arange(256, dtype=np.uint8)).astype(np.float64)
    c = np.arange(256) / 255.0
    exact = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    assert np.abs(table - exact).max() < 6e-8
    mids = (table[:-1] + table[1:]) / 2
    v = np.asarray(img, dtype=np.float32).astype(np.float64)
    want = np.where(v > 0, np.searchsorted(mids, v, side="left"), 0).astype(np.uint8)
    assert (got == want).all()
    return got


def pattern(h=32, w=48, seed=11):
    y, x = np.mgrid[0:h, 0:w]
    noise = np.random.default_rng(seed).random((h, w)) * 0.05
    img = np.stack([np.sin(x / 5) * 0.4 + 0.5, np.cos(y / 7) * 0.4 + 0.5, x * y / (h * w) + noise,
                    np.ones((h, w))], -1)
    return img.astype(np.float32)


def test_plan_table_and_applied_plan_equal_the_clis():
    img = pattern()
    uv = rng_uv(4000, lo=0.0, hi=1.0, seed=3)
    b = ts.backend("cpu")
    plan = ts.plan(img, uv, max_error=2e-2, wrap="mirror", calibration_ms=2)
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        np.save(d / "t.npy", img)
        np.save(d / "q.npy", uv)
        run_cli("plan", "--texture", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--max-error", "2e-2", "--wrap", "mirror", "--backends", "cpu", "--no-cache",
                "--calibration-ms", "2", "--out", str(d / "p.json"))
        cli = json.loads((d / "p.json").read_text())
        run_cli("sample", "--texture", str(d / "t.npy"), "--queries", str(d / "q.npy"),
                "--plan", str(d / "p.json"), "--out", str(d / "o.npy"))
        want = np.load(d / "o.npy")
        cli_plan = ts.Plan.from_json((d / "p.json").read_text())

    def errors(table):
        key = lambda c: (c["format"], c["filter"], c["weight_bits"], c["backend"], c["level"])  # noqa: E731
        return {key(c): (c["bound"], c["measured_error"], c["holdout_error"]) for c in table}

    ours, theirs = errors(plan.table), errors(cli["candidates"])
    assert ours.keys() == theirs.keys()
    differ = [k for k in ours if ours[k] != theirs[k]]
    print(f"plan table: {len(ours)} candidates, {len(differ)} with other errors than the CLI's; "
          f"chose {plan.choice['format']} {plan.choice['filter']} {plan.choice['weight_bits']} bits "
          f"level {plan.choice['level']}")
    assert not differ
    chosen = [c for c in plan.table if all(c[k] == v for k, v in plan.choice.items() if k in c)][0]
    assert chosen["holdout_error"] <= 2e-2 and chosen["measured_error"] <= 2e-2
    # The CLI's plan applied here samples the CLI's bits (the choice itself is timed: it may
    # differ between the two plans on a noisy machine, so the same plan goes to both).
    got = cli_plan.apply(b, img).sample(uv)
    n = int((got.view(np.uint32) != want.reshape(got.shape).view(np.uint32)).sum())
    print(f"applied plan: {n} of {got.size} floats differ from texsample sample --plan")
    assert n == 0
    assert ts.Plan.from_json(plan.to_json()).to_json() == plan.to_json()
    planned = plan.apply(b)
    assert planned.texture_bytes <= img.nbytes and planned.sample(uv).shape == (4000, 4)


def test_plan_errors():
    img = pattern()
    uv = rng_uv(500, seed=4)
    with pytest.raises(ValueError, match="metric"):
        ts.plan(img, uv, max_error=1e-2, metric="mean")
    with pytest.raises(ValueError):
        ts.plan(img, uv, max_error=-1.0)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        ts.plan(img, np.zeros((10, 3), np.float32), max_error=1e-2)
    plan = ts.plan(img, uv, max_error=1e-1, calibration_ms=1)
    b = ts.backend("cpu")
    with pytest.raises(ValueError, match="made for"):
        ts.Plan.from_json(plan.to_json()).apply(b)
    with pytest.raises(ValueError):
        plan.apply(b, pattern(h=16))  # another texture than the plan's


@pytest.mark.parametrize("name", ["stripes", "mirror_ball"])
def test_scene_renders_the_clis_png(name):
    scene = ts.Scene.load(SCENES / f"{name}.toml")
    c = ts.backend("cpu")
    img = scene.render(c)
    w, h = scene.size
    assert img.shape == (h, w, 3) and img.dtype == np.float32
    with tempfile.TemporaryDirectory() as d:
        out = pathlib.Path(d) / "o.png"
        run_cli("render", str(SCENES / f"{name}.toml"), "--out", str(out), "--backend", "cpu")
        want = read_png(out)[..., :3]
    n = int((to_8bit(img) != want).sum())
    print(f"scene {name}: {n} of {want.size} 8-bit values differ from the CLI's PNG")
    assert n == 0
    g = gpu_or_skip()
    on_gpu = scene.render(g)
    m = int((on_gpu.view(np.uint32) != img.view(np.uint32)).sum())
    print(f"scene {name}: {m} of {img.size} floats differ between cpu and gpu")
    assert m == 0


def test_planned_render_is_within_budget():
    text = (SCENES / "grazing_plane.toml").read_text().replace("width = 320", "width = 64") \
        .replace("height = 180", "height = 36")
    scene = ts.Scene.from_toml(text)
    r = scene.render_planned(ts.backend("cpu"), max_error=0.05)
    print(f"planned grazing plane 64x36: image error (max, rms) {r['image_error']}, default "
          f"{r['default_error']}; plans:", [(p["name"], p["chosen"]) for p in r["plans"]])
    assert r["image"].shape == (36, 64, 3) and r["reference"].shape == (36, 64, 3)
    assert all(p["holdout_error"] <= 0.05 and p["error"] <= 0.05 for p in r["plans"])
    assert float(np.abs(r["image"] - r["reference"]).max()) == pytest.approx(r["image_error"][0], abs=1e-6)
    with pytest.raises(ValueError):
        ts.Scene.from_toml("camera = 3")
    with pytest.raises(OSError):
        ts.Scene.load(SCENES / "no_such_scene.toml")
    assert CLI.exists()
