# Type stubs of the extension module (python/src/lib.rs); python/tests/test_stubs.py holds them to it.
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

Filter = Literal["nearest", "linear", "cubic-bspline", "catmull-rom", "cubic-a75"]
WrapMode = Literal["repeat", "mirror", "clamp", "border"]

class GpuError(RuntimeError): ...
class NoAdapter(GpuError): ...

class Texture1d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class Texture2d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class Texture3d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class TextureCube:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class MipTexture2d:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

class MipTextureCube:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def depth(self) -> int: ...
    @property
    def levels(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def format(self) -> str: ...
    @property
    def backend(self) -> str: ...

Texture = Union[Texture1d, Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube]
PerQuery = Union[float, npt.NDArray[np.float32]]
TexelArray = npt.NDArray[Union[np.float32, np.uint8, np.float16]]

class Backend:
    @property
    def name(self) -> str: ...
    def describe(self) -> str: ...
    def texture1d(self, img: TexelArray) -> Texture1d: ...
    def texture2d(self, img: TexelArray, *, srgb: bool = False) -> Texture2d: ...
    def texture3d(self, img: TexelArray) -> Texture3d: ...
    def cube(self, faces: TexelArray) -> TextureCube: ...
    def cube_from_cross(self, img: TexelArray) -> TextureCube: ...
    @overload
    def mipmap(self, texture: Texture2d) -> MipTexture2d: ...
    @overload
    def mipmap(self, texture: TextureCube) -> MipTextureCube: ...
    def prefilter(self, cube: TextureCube) -> MipTextureCube: ...
    def sphere_uv(
        self, normals: npt.NDArray[np.float32], views: Optional[npt.NDArray[np.float32]] = None
    ) -> npt.NDArray[np.float32]: ...
    def sphere_map(
        self,
        texture: Texture2d,
        normals: npt.NDArray[np.float32],
        views: Optional[npt.NDArray[np.float32]] = None,
        *,
        filter: Literal["nearest", "linear"] = "linear",
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    def latlong(
        self,
        texture: Union[Texture2d, MipTexture2d],
        dirs: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        spreads: Optional[PerQuery] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    def mirror(
        self,
        cube: TextureCube,
        normals: npt.NDArray[np.float32],
        views: npt.NDArray[np.float32],
        *,
        filter: Literal["nearest", "linear"] = "linear",
        seamless: bool = False,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    def procedural(
        self,
        kind: Literal["stripes", "checker", "noise"],
        points: npt.NDArray[np.float32],
        *,
        frequency: float,
        along: Union[Literal["x", "y", "z"], Tuple[float, float, float], None] = None,
        colors: Optional[Tuple[Tuple[float, float, float, float], Tuple[float, float, float, float]]] = None,
        seed: int = 0,
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    def bake(
        self,
        kind: Literal["stripes", "checker", "noise"],
        size: Tuple[int, int, int],
        bounds: Tuple[Tuple[float, float, float], Tuple[float, float, float]],
        *,
        frequency: float,
        along: Union[Literal["x", "y", "z"], Tuple[float, float, float], None] = None,
        colors: Optional[Tuple[Tuple[float, float, float, float], Tuple[float, float, float, float]]] = None,
        seed: int = 0,
        format: Literal["rgba8unorm", "rgba8unorm-srgb", "rgba16float", "rgba32float", "r32float", "r8unorm"] = "rgba8unorm",
    ) -> Texture3d: ...
    def barycentric(
        self,
        triangles: npt.NDArray[np.float32],
        queries: npt.NDArray[np.float32],
        viewport: Tuple[float, float],
        *,
        affine: bool = False,
    ) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32], npt.NDArray[np.uint8]]: ...
    def sample(
        self,
        texture: Texture,
        queries: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        roughness: Optional[PerQuery] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        out: Optional[npt.NDArray[np.float32]] = None,
    ) -> npt.NDArray[np.float32]: ...
    @overload
    def backward(
        self,
        texture: Union[Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube],
        queries: npt.NDArray[np.float32],
        grad_out: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        coords: Literal[False] = False,
    ) -> Union[npt.NDArray[np.float32], List[npt.NDArray[np.float32]]]: ...
    @overload
    def backward(
        self,
        texture: Union[Texture2d, Texture3d, TextureCube, MipTexture2d, MipTextureCube],
        queries: npt.NDArray[np.float32],
        grad_out: npt.NDArray[np.float32],
        *,
        filter: Filter = "linear",
        wrap: WrapMode = "repeat",
        wrap_v: Optional[WrapMode] = None,
        wrap_w: Optional[WrapMode] = None,
        border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
        matrix: Optional[npt.ArrayLike] = None,
        weight_bits: int = 24,
        seamless: bool = False,
        lod: Optional[PerQuery] = None,
        grads: Optional[npt.NDArray[np.float32]] = None,
        cones: Optional[npt.NDArray[np.float32]] = None,
        mip_filter: Literal["nearest", "linear"] = "linear",
        max_aniso: int = 1,
        lod_bias: float = 0.0,
        min_lod: Optional[float] = None,
        max_lod: Optional[float] = None,
        cone_scale: float = 1.0,
        coords: Literal[True],
    ) -> Tuple[Union[npt.NDArray[np.float32], List[npt.NDArray[np.float32]]], npt.NDArray[np.float32]]: ...

def backend(kind: Literal["cpu", "gpu", "auto"] = "auto", threads: Optional[int] = None) -> Backend: ...
def srgb_encode(values: npt.NDArray[np.float32]) -> npt.NDArray[np.uint8]: ...
def srgb_decode(codes: npt.NDArray[np.uint8]) -> npt.NDArray[np.float32]: ...

class Plan:
    @property
    def choice(self) -> Dict[str, Any]: ...
    @property
    def table(self) -> List[Dict[str, Any]]: ...
    @property
    def max_error(self) -> float: ...
    @property
    def metric(self) -> str: ...
    def to_json(self) -> str: ...
    def text(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Plan: ...
    def apply(self, backend: Backend, texture: Optional[Union[Texture2d, TexelArray]] = None) -> PlannedTexture2d: ...

class PlannedTexture2d:
    def sample(
        self, queries: npt.NDArray[np.float32], *, out: Optional[npt.NDArray[np.float32]] = None
    ) -> npt.NDArray[np.float32]: ...
    @property
    def texture_bytes(self) -> int: ...
    @property
    def variant(self) -> str: ...

def plan(
    texture: Union[Texture2d, TexelArray],
    queries: npt.NDArray[np.float32],
    *,
    max_error: float,
    metric: Literal["max", "rms"] = "max",
    holdout: Optional[npt.NDArray[np.float32]] = None,
    wrap: WrapMode = "repeat",
    wrap_v: Optional[WrapMode] = None,
    border: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    matrix: Optional[npt.ArrayLike] = None,
    backends: Optional[Sequence[Backend]] = None,
    calibration_ms: int = 30,
    cache: Optional[str] = None,
) -> Plan: ...

class Scene:
    @staticmethod
    def load(path: str) -> Scene: ...
    @staticmethod
    def from_toml(text: str, folder: Optional[str] = None) -> Scene: ...
    @property
    def size(self) -> Tuple[int, int]: ...
    def render(self, backend: Backend, samples: int = 1) -> npt.NDArray[np.float32]: ...
    def render_planned(
        self, backend: Backend, *, max_error: float, metric: Literal["max", "rms"] = "max"
    ) -> Dict[str, Any]: ...
