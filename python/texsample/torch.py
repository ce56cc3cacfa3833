"""texsample for PyTorch: lookups as autograd functions whose backward pass is texsample's
deterministic one (texel gradients summed in a fixed point: the same bits on every run, thread
count and backend).

>>> import torch, texsample as ts, texsample.torch
>>> tex = torch.zeros(8, 8, 4, requires_grad=True)
>>> uv = torch.rand(100, 2)
>>> v = ts.torch.sample(tex, uv, wrap="clamp")          # (100, 4)
>>> v.sum().backward()
>>> tex.grad.shape
torch.Size([8, 8, 4])

Tensors: CPU float32 tensors cross as numpy views (no copy; the texture is copied once into
texsample's texture, as `Backend.texture2d` does); other dtypes are cast to float32 and the
results cast back (float64 in, float64 out, computed in float32). CUDA (or other device)
tensors take a documented host round trip: they are copied to the host, looked up on the given
backend (a texsample GPU backend is its own wgpu device, not the tensor's CUDA context), and
the results copied back to the tensor's device.

The texture may also be a `texsample.Texture2d` / `TextureCube` already on the backend (no
upload per call; no texel gradient, the coordinate gradient only).
"""

from typing import Optional, Tuple

import numpy as np
import torch

from . import _texsample

_default = {}


def default_backend() -> "_texsample.Backend":
    """The backend used when none is given: one CPU backend (all cores), made once."""
    if "cpu" not in _default:
        _default["cpu"] = _texsample.backend("cpu")
    return _default["cpu"]


def _host(t: torch.Tensor) -> np.ndarray:
    """A float32 numpy view of a tensor (a copy only where it is on another device, not
    contiguous or not float32)."""
    t = t.detach()
    if t.device.type != "cpu":
        t = t.cpu()
    if t.dtype != torch.float32:
        t = t.to(torch.float32)
    return t.contiguous().numpy()


def _back(a: np.ndarray, like: Tuple[torch.dtype, torch.device]) -> torch.Tensor:
    """A numpy result as a tensor of `like`'s dtype on its device (no copy for float32 on the
    CPU)."""
    dtype, device = like
    t = torch.from_numpy(a)
    if dtype != torch.float32:
        t = t.to(dtype)
    if device.type != "cpu":
        t = t.to(device)
    return t


class _Sample(torch.autograd.Function):
    """One lookup of `Backend.sample` and its backward pass `Backend.backward`."""

    @staticmethod
    def forward(ctx, texels, queries, backend, upload, fixed, kwargs):
        tex = fixed if fixed is not None else upload(backend, _host(texels))
        out = backend.sample(tex, _host(queries), **kwargs)
        ctx.backend, ctx.tex, ctx.kwargs = backend, tex, kwargs
        ctx.texel_grad = fixed is None
        ctx.texels_like = (texels.dtype, texels.device)
        ctx.save_for_backward(queries)
        return _back(out, (queries.dtype, queries.device))

    @staticmethod
    def backward(ctx, grad_out):
        (queries,) = ctx.saved_tensors
        want_texels = ctx.texel_grad and ctx.needs_input_grad[0]
        want_coords = ctx.needs_input_grad[1]
        if not (want_texels or want_coords):
            return None, None, None, None, None, None
        r = ctx.backend.backward(
            ctx.tex, _host(queries), _host(grad_out), coords=want_coords, **ctx.kwargs
        )
        dt, dq = r if want_coords else (r, None)
        dt = _back(dt, ctx.texels_like) if want_texels else None
        dq = _back(dq, (queries.dtype, queries.device)) if want_coords else None
        return dt, dq, None, None, None, None


def _fixed(texture, kind):
    """`texture` if it is already a texsample texture of `kind`, None for a tensor."""
    if isinstance(texture, kind):
        return texture
    if isinstance(texture, torch.Tensor):
        return None
    raise TypeError(
        f"texture must be a torch.Tensor or a texsample {kind.__name__}; got {type(texture).__name__}"
    )


def sample(
    texture,
    uv: torch.Tensor,
    *,
    backend: Optional["_texsample.Backend"] = None,
    filter: str = "linear",
    wrap: str = "repeat",
    wrap_v: Optional[str] = None,
    border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    matrix=None,
    weight_bits: int = 24,
) -> torch.Tensor:
    """A 2D lookup as an autograd function: `texture` an (H, W, C) tensor (C = 1 or 4; its
    gradient is the texel gradient) or a texsample Texture2d (no texel gradient), `uv` an
    (N, 2) tensor (its gradient is the coordinate gradient, right-sided at texel boundaries).
    Returns (N, C). The keywords are `Backend.sample`'s; `backend` defaults to
    `default_backend()`."""
    fixed, backend = _fixed(texture, _texsample.Texture2d), backend or default_backend()
    kwargs = dict(filter=filter, wrap=wrap, wrap_v=wrap_v, border=border, matrix=matrix,
                  weight_bits=weight_bits)
    texels = texture if fixed is None else torch.zeros(0, dtype=uv.dtype, device=uv.device)
    return _Sample.apply(texels, uv, backend, lambda b, a: b.texture2d(a), fixed, kwargs)


def sample_cube(
    faces,
    dirs: torch.Tensor,
    *,
    backend: Optional["_texsample.Backend"] = None,
    filter: str = "linear",
    seamless: bool = False,
    border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
) -> torch.Tensor:
    """A cube-map lookup as an autograd function: `faces` a (6, S, S, C) tensor (+X, -X, +Y,
    -Y, +Z, -Z; its gradient is the texel gradient, face by face) or a texsample TextureCube,
    `dirs` an (N, 3) tensor of directions (its gradient is orthogonal to each direction).
    Returns (N, 4); `border` is the color of a direction that picks no face."""
    fixed, backend = _fixed(faces, _texsample.TextureCube), backend or default_backend()
    kwargs = dict(filter=filter, seamless=seamless, border=border)
    texels = faces if fixed is None else torch.zeros(0, dtype=dirs.dtype, device=dirs.device)
    return _Sample.apply(texels, dirs, backend, lambda b, a: b.cube(a), fixed, kwargs)


__all__ = ["default_backend", "sample", "sample_cube"]
