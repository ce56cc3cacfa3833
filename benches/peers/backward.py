#!/usr/bin/env python3
"""The peers' backward passes on exactly the data of our backward bench, timed as ours are.

Run through benches/peers/backward.sh, which first runs `cargo bench --bench backward` with
TEXSAMPLE_BENCH_DUMP set (texture, queries per workload, upstream gradients, our f64 adjoints as
.npy) and our rows in backward.json. Here, in the venv of peers.py (target/peers-venv: drjit,
torch), on TEXSAMPLE_PEERS_THREADS threads (default 2, as our CPU rows):

- torch `grid_sample` (bilinear, align_corners=False, padding_mode='border' = clamp) forward,
  then `backward` of sum(out * g) with respect to the input (texel gradient) and the grid
  (coordinate gradient: d/du = 2 d/dgrid_x, as grid = 2u - 1); and its `mode="bicubic"` (cubic
  convolution, a = -0.75) beside our `Filter::CubicA75` on the spread workload;
- Dr.Jit `Texture2f` (LLVM, AD): the texture built from a grad-enabled tensor, eval at the
  grad-enabled positions, `dr.backward` of sum(out * g), both gradients read; and its
  `eval_cubic` (the uniform cubic B-spline) beside our `Filter::CubicBSpline` on spread.

Timing: forward + backward together (the peers' backward needs its forward's graph), warm (one
call first), host wall time, median of 5, results forced (`.numpy()`, `dr.eval`/`dr.sync_thread`).
Errors: max |peer - f64 adjoint| / max |f64 adjoint| for the texel and coordinate gradients (the
same measure as our rows); "same bits": two calls' texel gradients compared.
"""

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (the venv bootstrap and the timing)

DATA = os.environ.get("TEXSAMPLE_PEERS_DATA", os.path.join(peers.ROOT, "target", "peers-data-backward"))
# (workload, cubic): bilinear on the three workloads, each peer's cubic filter on spread.
CASES = [("spread", False), ("2x2_block", False), ("one_texel", False), ("spread", True)]


def rel(got, ref):
    import numpy as np

    m = float(np.abs(ref).max())
    return float(np.abs(got.astype(np.float64) - ref).max()) / max(m, 1e-300)


def main():
    import numpy as np

    threads = int(os.environ.get("TEXSAMPLE_PEERS_THREADS", "2"))
    ours_dir = os.environ["TEXSAMPLE_PEERS_OURS"]
    out_dir = os.environ.get("TEXSAMPLE_PEERS_RESULTS", ours_dir)
    with open(os.path.join(ours_dir, "backward.json")) as f:
        ours = json.load(f)
    tex = np.load(os.path.join(DATA, "texture.npy"))
    g = np.load(os.path.join(DATA, "grads.npy"))
    H, W, C = tex.shape
    rows = []
    libs = []
    try:
        import torch

        torch.set_num_threads(threads)

        def torch_run(q, cubic):
            mode = "bicubic" if cubic else "bilinear"
            inp0 = torch.from_numpy(tex).permute(2, 0, 1).unsqueeze(0).contiguous()
            grid0 = torch.from_numpy(q * 2.0 - 1.0).view(1, 1, -1, 2)
            gg = torch.from_numpy(g.T.copy()).view(1, C, 1, -1)

            def call():
                inp = inp0.clone().requires_grad_(True)
                grid = grid0.clone().requires_grad_(True)
                out = torch.nn.functional.grid_sample(inp, grid, mode=mode, padding_mode="border", align_corners=False)
                out.backward(gg)
                return (inp.grad[0].permute(1, 2, 0).numpy().copy(), (2.0 * grid.grad.view(-1, 2)).numpy().copy())

            return call

        libs.append(("torch grid_sample", torch.__version__, torch_run, "cubic-a75"))
    except Exception as e:  # noqa: BLE001
        print(f"backward peers: torch unavailable ({e}): skipped", flush=True)
    try:
        import drjit as dr
        from drjit.llvm.ad import Array2f, Float, TensorXf, Texture2f

        dr.set_thread_count(threads)

        def drjit_run(q, cubic):
            gs = [Float(np.ascontiguousarray(g[:, c])) for c in range(C)]
            qu, qv = np.ascontiguousarray(q[:, 0]), np.ascontiguousarray(q[:, 1])

            def call():
                ten = TensorXf(tex)
                dr.enable_grad(ten)
                t = Texture2f(ten, filter_mode=dr.FilterMode.Linear, wrap_mode=dr.WrapMode.Clamp)
                u, v = Float(qu), Float(qv)
                dr.enable_grad(u, v)
                out = t.eval_cubic(Array2f(u, v)) if cubic else t.eval(Array2f(u, v))
                loss = dr.sum(out[0] * gs[0] + out[1] * gs[1] + out[2] * gs[2] + out[3] * gs[3])
                dr.backward(loss)
                dt, du, dv = dr.grad(ten), dr.grad(u), dr.grad(v)
                dr.eval(dt, du, dv)
                dr.sync_thread()
                return (np.array(dt).reshape(H, W, C), np.stack([np.array(du), np.array(dv)], axis=1))

            return call

        libs.append(("Dr.Jit Texture2f AD (LLVM)", dr.__version__, drjit_run, "cubic-bspline"))
    except Exception as e:  # noqa: BLE001
        print(f"backward peers: drjit unavailable ({e}): skipped", flush=True)
    for w, cubic in CASES:
        q = np.load(os.path.join(DATA, f"queries_{w}.npy"))
        n = q.shape[0]
        for name, version, make, cubic_filter in libs:
            ours_filter = cubic_filter if cubic else "linear"
            suffix = f"_{cubic_filter}" if cubic else ""
            ref_t = np.load(os.path.join(DATA, f"ref_texels_{w}{suffix}.npy"))
            ref_q = np.load(os.path.join(DATA, f"ref_dq_{w}{suffix}.npy"))
            call = make(q, cubic)
            a = call()
            (med, lo, hi) = peers.median_timing(call)
            b = call()
            same = bool(np.array_equal(a[0].view(np.uint32), b[0].view(np.uint32)))
            rows.append(dict(library=name + (" " + ("bicubic" if "torch" in name else "eval_cubic") if cubic else ""),
                             version=version, workload=w.replace("_", " "), filter=ours_filter, mqps=n / med / 1e6,
                             mqps_min=n / hi / 1e6, mqps_max=n / lo / 1e6, err_texels=rel(b[0], ref_t),
                             err_dq=rel(b[1], ref_q), deterministic=same))
            print(f"{rows[-1]['library']} {w}: {rows[-1]['mqps']:.2f} Mq/s", flush=True)
    # Ours, same data, same run: the CPU rows' forward + backward (texels + dq where measured).
    def ours_row(workload, op):
        for r in ours["rows"]:
            if r["backend"].startswith("cpu") and r["workload"] == workload and r["op"] == op:
                return r
        return None

    lines = [
        "# 2D backward pass beside the peers (CPU, same data, same run)",
        "",
        f"{W}x{H} rgba32float noise, {ours['queries']} queries, clamp; bilinear, and each peer's cubic filter beside "
        f"ours of the same definition (torch bicubic = our cubic-a75, Dr.Jit eval_cubic = our cubic-bspline); "
        f"{threads} threads; CPU: {ours['cpu']}.",
        "Peers: forward + backward (texel and coordinate gradients) per call, as their autograd needs the forward; ours: "
        "the forward and the backward (texels + dq on spread, texels on the others) timed apart and combined "
        "(1 / (1/fwd + 1/bwd)). Errors: max |x - f64 adjoint| / max |f64 adjoint|. Same bits: two calls compared.",
        "",
        "| workload | filter | library | Mq/s (fwd+bwd) | range | texel grad err | dq err | same bits | texsample Mq/s | texsample texel err | texsample dq err | texsample / peer |",
        "|---|---|---|---:|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        w, f = r["workload"], r["filter"]
        fwd = ours_row(w, f"forward {f}")
        bwd = ours_row(w, f"backward {f}, texels + dq") or ours_row(w, f"backward {f}, texels")
        mine = 1.0 / (1.0 / fwd["mqps"] + 1.0 / bwd["mqps"]) if fwd and bwd else float("nan")
        r["texsample_mqps"] = mine
        r["texsample_err_texels"] = bwd["err_texels"] if bwd else None
        r["texsample_err_dq"] = bwd.get("err_dq") if bwd else None
        dq = "-" if r["texsample_err_dq"] is None else f"{r['texsample_err_dq']:.1e}"
        lines.append(
            f"| {w} | {f} | {r['library']} {r['version']} | {r['mqps']:.2f} | {r['mqps_min']:.2f}..{r['mqps_max']:.2f} "
            f"| {r['err_texels']:.1e} | {r['err_dq']:.1e} | {'yes' if r['deterministic'] else 'NO'} "
            f"| {mine:.2f} | {r['texsample_err_texels']:.1e} | {dq} | {mine / r['mqps']:.2f}x |"
        )
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "backward-peers.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out_dir, "backward-peers.json"), "w") as f:
        json.dump({"threads": threads, "rows": rows}, f, indent=1)
    print("\n".join(lines))


if __name__ == "__main__":
    # TEXSAMPLE_PEERS_SYSTEM=1: this interpreter as it is (as peers.py).
    if not peers.in_venv() and os.environ.get("TEXSAMPLE_PEERS_SYSTEM", "0") in ("", "0"):
        peers.bootstrap()
    main()
