"""The Python examples run and do what they say: the Adam fit (torch and numpy) converges to the
same texture on both loops' terms, a shipped scene renders to the CLI's PNG, and the Dask
sharding equals the single-process lookup bit for bit."""

import os
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import texsample as ts
from test_plan_scene import read_png, to_8bit
from test_sample import run_cli

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "python"


def run(script, *args):
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    print(r.stdout.strip())
    return r.stdout


def test_fit_texture_numpy_and_torch():
    out = run("fit_texture.py", "--numpy", "--steps", "200")
    assert "final loss" in out and float(out.split("final loss ")[1].split(",")[0]) < 1e-3
    try:
        import torch  # noqa: F401
    except ImportError:
        if os.environ.get("TEXSAMPLE_REQUIRE_EXTRAS") == "1":
            pytest.fail("TEXSAMPLE_REQUIRE_EXTRAS=1 but torch is not installed")
        pytest.skip("torch is not installed")
    out = run("fit_texture.py", "--steps", "200")
    assert out.startswith("torch Adam") and float(out.split("final loss ")[1].split(",")[0]) < 1e-3


def test_render_scene_writes_the_clis_png():
    with tempfile.TemporaryDirectory() as d:
        d = pathlib.Path(d)
        run("render_scene.py", str(ROOT / "scenes" / "mirror_ball.toml"), str(d / "py.png"), "--backend", "cpu")
        run_cli("render", str(ROOT / "scenes" / "mirror_ball.toml"), "--out", str(d / "cli.png"), "--backend", "cpu")
        a, b = read_png(d / "py.png"), read_png(d / "cli.png")[..., :3]
    n = int((a != b).sum())
    print(f"render_scene.py vs texsample render: {n} of {a.size} 8-bit values differ")
    assert n == 0


def test_dask_sharding_is_the_single_process_lookup():
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        if os.environ.get("TEXSAMPLE_REQUIRE_EXTRAS") == "1":
            pytest.fail("TEXSAMPLE_REQUIRE_EXTRAS=1 but dask[distributed] is not installed")
        pytest.skip("dask is not installed")
    # The example by its module name, here and in the workers (they inherit PYTHONPATH).
    sys.path.insert(0, str(EXAMPLES))
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(EXAMPLES), os.environ.get("PYTHONPATH")]))
    import dask_sample as ds
    rng = np.random.default_rng(3)
    img = rng.random((64, 96, 4), dtype=np.float32)
    uv = rng.uniform(-1, 2, (300_000, 2)).astype(np.float32)
    uv[:3] = [[np.nan, 0], [1e7, -1e-9], [0.5, 0.5]]
    one = ts.backend("cpu", threads=1)
    t = one.texture2d(img)
    want = one.sample(t, uv)
    want_sums = np.stack([one.sample(t, ds.chunk_queries(i, 50_000)).astype(np.float64).sum(0)
                          for i in range(6)])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
        tex = ds.broadcast(client, img)
        got = ds.sample_sharded(tex, img, uv, chunk=40_000)  # 8 chunks, the last one short
        sums = ds.sums_sharded(tex, 6, 50_000)
        workers = len(client.scheduler_info()["workers"])
    n = int((got.view(np.uint32) != want.view(np.uint32)).sum())
    m = int((sums.view(np.uint64) != want_sums.view(np.uint64)).sum())
    print(f"dask, {workers} workers: {n} of {got.size} floats and {m} of {sums.size} chunk sums "
          f"differ from one process")
    assert workers == 2 and n == 0 and m == 0
