//! The subcommands' arguments, and the parsers of their small values (border color, viewport,
//! backend), checked before any file is touched.

use glam::Vec4;
use std::path::PathBuf;
use texsample::{AnyBackend, Cpu, Error, Gpu};

/// The wrap modes of `sample` and `plan`: one for every axis, or one an axis.
#[derive(clap::Args)]
pub struct WrapArgs {
    /// Wrap mode on every axis: repeat, mirror, clamp or border.
    #[arg(long, value_name = "MODE", conflicts_with_all = ["wrap_u", "wrap_v", "wrap_w"])]
    pub wrap: Option<String>,
    /// Wrap mode across the width.
    #[arg(long, value_name = "MODE")]
    pub wrap_u: Option<String>,
    /// Wrap mode across the height (2D, 3D).
    #[arg(long, value_name = "MODE")]
    pub wrap_v: Option<String>,
    /// Wrap mode across the depth (3D).
    #[arg(long, value_name = "MODE")]
    pub wrap_w: Option<String>,
}

impl WrapArgs {
    /// u, v, w (default repeat), parsed.
    pub fn parse(&self) -> Result<[texsample::Wrap; 3], Error> {
        let of = |axis: &Option<String>| {
            self.wrap
                .as_deref()
                .or(axis.as_deref())
                .unwrap_or("repeat")
                .parse::<texsample::Wrap>()
        };
        Ok([of(&self.wrap_u)?, of(&self.wrap_v)?, of(&self.wrap_w)?])
    }
}

#[derive(clap::Args)]
pub struct SampleArgs {
    /// Texture: image file (png, jpg, hdr, exr) or .npy (H, W, C) for 2D; .npy (W, C) for 1D;
    /// .npy (D, H, W, C) for 3D.
    #[arg(long, value_name = "IMG")]
    pub texture: PathBuf,
    /// Queries: .npy (N, 2) float32 for 2D, (N, 1) for 1D, (N, 3) for 3D.
    #[arg(long, value_name = "Q.npy")]
    pub queries: PathBuf,
    /// Output: .npy (N, 4) or (N, 1) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// Also the first derivatives of the 2D lookup with respect to the query: .npy (N, 2C)
    /// float32, d/du of each of the C channels, then d/dv (linear: right-sided at texel
    /// boundaries; nearest: zero).
    #[arg(long, value_name = "D.npy", conflicts_with_all = ["mipmap", "plan"])]
    pub out_derivatives: Option<PathBuf>,
    /// nearest, linear, cubic-bspline, catmull-rom or cubic-a75 (the cubic filters: 2D and
    /// 3D lookups).
    #[arg(long, default_value = "linear")]
    pub filter: String,
    #[command(flatten)]
    pub wraps: WrapArgs,
    /// Border color R,G,B,A (clamp to border, and non-finite queries).
    #[arg(long, value_name = "R,G,B,A", default_value = "0,0,0,0")]
    pub border: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// 2D: build the texture's mip chain and sample it by level of detail (level 0 unless
    /// --lod or --grads give one).
    #[arg(long)]
    pub mipmap: bool,
    /// Between levels: nearest or linear (trilinear).
    #[arg(
        long,
        value_name = "FILTER",
        default_value = "linear",
        requires = "mipmap"
    )]
    pub mip_filter: String,
    /// Levels of detail: .npy (N, 1) float32, one per query.
    #[arg(
        long,
        value_name = "L.npy",
        requires = "mipmap",
        conflicts_with = "grads"
    )]
    pub lod: Option<PathBuf>,
    /// Screen derivatives: .npy (N, 4) float32 (du/dx, dv/dx, du/dy, dv/dy) in texture
    /// coordinates per pixel (with --mipmap, or with a footprint --plan).
    #[arg(long, value_name = "G.npy")]
    pub grads: Option<PathBuf>,
    /// Anisotropic taps at most, 1 to 16 (with --grads).
    #[arg(long, value_name = "K", default_value_t = 1, requires = "mipmap")]
    pub max_aniso: u32,
    /// Added to every lod (levels).
    #[arg(
        long,
        value_name = "B",
        default_value_t = 0.0,
        requires = "mipmap",
        allow_negative_numbers = true
    )]
    pub lod_bias: f32,
    /// Apply a plan (from `texsample plan`): its format, level, filter, weight bits, wraps,
    /// border and backend; the texture must be the one it was made for.
    #[arg(
        long,
        value_name = "PLAN.json",
        conflicts_with_all = ["mipmap", "filter", "wrap", "wrap_u", "wrap_v", "wrap_w", "border", "backend"]
    )]
    pub plan: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct BackwardArgs {
    /// Texture: image file (png, jpg, hdr, exr) or .npy (H, W, C); .npy (D, H, W, C) for 3D.
    #[arg(
        long,
        value_name = "IMG",
        required_unless_present_any = ["faces", "cross"],
        conflicts_with_all = ["faces", "cross"]
    )]
    pub texture: Option<PathBuf>,
    /// A cube map: six face images +X,-X,+Y,-Y,+Z,-Z (the queries are directions).
    #[arg(long, value_name = "PX,NX,PY,NY,PZ,NZ", conflicts_with = "cross")]
    pub faces: Option<String>,
    /// A cube map as one horizontal cross.
    #[arg(long, value_name = "IMG")]
    pub cross: Option<PathBuf>,
    /// Cube maps: filter across face edges (linear only).
    #[arg(long)]
    pub seamless: bool,
    /// Queries: .npy (N, 2) float32 (u, v), or (N, 3) (u, v, w) for 3D, directions (N, 3) for
    /// a cube map.
    #[arg(long, value_name = "Q.npy")]
    pub queries: PathBuf,
    /// Upstream gradients: .npy (N, C) float32, C the texture's channels (1 or 4).
    #[arg(long, value_name = "G.npy")]
    pub grad_out: PathBuf,
    /// Texel gradient: .npy (H, W, C) float32, (D, H, W, C) for 3D, (6, N, N, C) for a cube map
    /// (faces +X,-X,+Y,-Y,+Z,-Z).
    #[arg(long, value_name = "DT.npy")]
    pub out_texture: PathBuf,
    /// Coordinate gradient: .npy (N, 2) or (N, 3) float32 (d/du, d/dv[, d/dw] of sum_c g_c
    /// value_c; a cube map: d/dx, d/dy, d/dz of the direction).
    #[arg(long, value_name = "DQ.npy")]
    pub out_queries: Option<PathBuf>,
    /// nearest, linear, cubic-bspline, catmull-rom or cubic-a75 (the cubic filters: 2D and
    /// 3D lookups).
    #[arg(long, default_value = "linear")]
    pub filter: String,
    #[command(flatten)]
    pub wraps: WrapArgs,
    /// Border color R,G,B,A (clamp to border, and non-finite queries; cube maps: the color of
    /// directions that select no face).
    #[arg(long, value_name = "R,G,B,A", default_value = "0,0,0,0")]
    pub border: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

#[derive(clap::Args)]
pub struct PlanArgs {
    /// Texture (the full-precision truth): image file (png, jpg, hdr, exr) or .npy (H, W, C)
    /// for 2D, .npy (D, H, W, C) for 3D.
    #[arg(
        long,
        value_name = "IMG",
        required_unless_present_any = ["faces", "cross"],
        conflicts_with_all = ["faces", "cross"]
    )]
    pub texture: Option<PathBuf>,
    /// A cube map: six face images +X,-X,+Y,-Y,+Z,-Z (the queries are directions).
    #[arg(long, value_name = "PX,NX,PY,NY,PZ,NZ", conflicts_with = "cross")]
    pub faces: Option<String>,
    /// A cube map as one horizontal cross.
    #[arg(long, value_name = "IMG")]
    pub cross: Option<PathBuf>,
    /// --texture is a cube map in the horizontal-cross layout (the same as --cross IMG).
    #[arg(long, requires = "texture")]
    pub cube: bool,
    /// The query sample: .npy (N, 2) float32 (u, v) for 2D, (N, 3) (u, v, w) for 3D,
    /// directions (N, 3) for a cube map.
    #[arg(long, value_name = "Q.npy")]
    pub queries: PathBuf,
    /// The error budget.
    #[arg(long, value_name = "E")]
    pub max_error: f64,
    /// max (largest absolute difference) or rms, over every channel of every query.
    #[arg(long, default_value = "max")]
    pub metric: String,
    #[command(flatten)]
    pub wraps: WrapArgs,
    /// Border color R,G,B,A (cube maps: the color of directions that select no face).
    #[arg(long, value_name = "R,G,B,A", default_value = "0,0,0,0")]
    pub border: String,
    /// 2D: screen derivatives of the queries, .npy (N, 4) float32 (du/dx, dv/dx, du/dy, dv/dy):
    /// plans lookups by footprint, with mip-mapped candidates (nearest mip, trilinear,
    /// anisotropic) measured against the footprint's box integral.
    #[arg(long, value_name = "G.npy", conflicts_with = "holdout")]
    pub grads: Option<PathBuf>,
    /// Held-out queries, shaped as the sample (default: every fourth query of the sample).
    #[arg(long, value_name = "H.npy")]
    pub holdout: Option<PathBuf>,
    /// cpu, or all (the CPU and the GPU when one opens).
    #[arg(long, default_value = "all")]
    pub backends: String,
    /// Time each variant on this many queries (the sample repeated): the scene's size.
    #[arg(long, value_name = "N")]
    pub scene_queries: Option<usize>,
    /// Milliseconds of timing per variant.
    #[arg(long, value_name = "MS", default_value_t = 30)]
    pub calibration_ms: u64,
    /// Time every variant again instead of reading ~/.cache/texsample/calibration.json.
    #[arg(long)]
    pub no_cache: bool,
    /// Where to write the plan (JSON).
    #[arg(long, value_name = "PLAN.json")]
    pub out: PathBuf,
}

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file (TOML; see scenes/ for the lecture's scenes).
    pub scene: PathBuf,
    /// Where to write the image (PNG).
    #[arg(long, value_name = "IMG.png")]
    pub out: PathBuf,
    /// Plan every material's lookup under this error (measured in the image against the
    /// reference render, 32 x 32 rays a pixel) and print the plans.
    #[arg(long, value_name = "E")]
    pub max_error: Option<f64>,
    /// Render the reference image instead: K x K stratified sub-pixel rays a pixel, every
    /// lookup in f64 at full precision, box-filtered.
    #[arg(long, value_name = "K", conflicts_with = "max_error")]
    pub reference: Option<u32>,
    /// Samples a pixel per axis of the default render (K x K, box-filtered).
    #[arg(long, value_name = "K", default_value_t = 1, conflicts_with_all = ["max_error", "reference"])]
    pub samples: u32,
    /// Also render the 32 x 32 reference and print the image's error against it.
    #[arg(long, conflicts_with_all = ["max_error", "reference"])]
    pub measure: bool,
    /// max or rms (with --max-error).
    #[arg(long, default_value = "max")]
    pub metric: String,
    /// cpu, gpu, or auto. With --max-error: cpu plans CPU variants only, auto adds the GPU's
    /// where one opens, gpu requires one.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// With --max-error: time every candidate again instead of reading the timings cached in
    /// ~/.cache/texsample/calibration.json (the same scene on the same machine plans alike).
    #[arg(long)]
    pub no_cache: bool,
    /// Write the linear values as 8-bit (round(clamp(c, 0, 1) * 255)) instead of sRGB-encoded
    /// (the default: what a display expects).
    #[arg(long)]
    pub linear: bool,
}

#[derive(clap::Args)]
pub struct BaryArgs {
    /// Triangles: .npy (M, 3, 6) float32.
    #[arg(long, value_name = "T.npy")]
    pub triangles: PathBuf,
    /// Queries: .npy (N, 3) float32 (pixel x, pixel y, triangle index).
    #[arg(long, value_name = "Q.npy")]
    pub queries: PathBuf,
    /// Framebuffer size in pixels.
    #[arg(long, value_name = "W,H")]
    pub viewport: String,
    /// Output: .npy (N, 7) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// Screen-linear interpolation instead of perspective-correct.
    #[arg(long)]
    pub affine: bool,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

#[derive(clap::Args)]
pub struct CubeArgs {
    /// Six face images, comma-separated, in the order +X,-X,+Y,-Y,+Z,-Z.
    #[arg(
        long,
        value_name = "PX,NX,PY,NY,PZ,NZ",
        conflicts_with = "cross",
        required_unless_present = "cross"
    )]
    pub faces: Option<String>,
    /// One image in the horizontal-cross layout.
    #[arg(long, value_name = "IMG")]
    pub cross: Option<PathBuf>,
    /// Directions: .npy (N, 3) float32.
    #[arg(long, value_name = "D.npy")]
    pub dirs: PathBuf,
    /// Apply a plan (from `texsample plan --faces|--cross`): its format, level, filter,
    /// seamless and backend.
    #[arg(
        long,
        value_name = "PLAN.json",
        conflicts_with_all = ["filter", "seamless", "backend", "mipmap"]
    )]
    pub plan: Option<PathBuf>,
    /// Output: .npy (N, 4) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// nearest or linear.
    #[arg(long, default_value = "linear")]
    pub filter: String,
    /// Filter across face edges (linear only).
    #[arg(long)]
    pub seamless: bool,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Prefilter the environment for rough reflections and look it up by roughness (0, the
    /// mirror, unless --roughness gives one per direction).
    #[arg(long)]
    pub mipmap: bool,
    /// Roughness per direction, 0 (mirror) to 1: .npy (N, 1) float32.
    #[arg(long, value_name = "R.npy", requires = "mipmap")]
    pub roughness: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct SphereArgs {
    /// Sphere-map image: png, jpg, hdr, exr, or .npy (H, W, C).
    #[arg(long, value_name = "IMG")]
    pub texture: PathBuf,
    /// Normals: .npy (N, 3) float32.
    #[arg(long, value_name = "N.npy")]
    pub normals: PathBuf,
    /// View directions, eye to point: .npy (N, 3) float32 (view-dependent form).
    #[arg(long, value_name = "V.npy")]
    pub view: Option<PathBuf>,
    /// Output: .npy (N, 4) or (N, 1) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// nearest or linear.
    #[arg(long, default_value = "linear")]
    pub filter: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

#[derive(clap::Args)]
pub struct LatlongArgs {
    /// Panorama: png, jpg, hdr, exr, or .npy (H, W, C); row 0 is +y (up).
    #[arg(long, value_name = "PANO")]
    pub texture: PathBuf,
    /// Directions: .npy (N, 3) float32 (need not be normalized).
    #[arg(long, value_name = "D.npy")]
    pub dirs: PathBuf,
    /// Output: .npy (N, 4) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// nearest, linear, cubic-bspline, catmull-rom or cubic-a75.
    #[arg(long, default_value = "linear")]
    pub filter: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

#[derive(clap::Args)]
pub struct ProceduralArgs {
    /// stripes, checker or noise.
    #[arg(long)]
    pub kind: String,
    /// The frequency: stripes' omega (bright where sin(omega x) > 0), cells per unit for
    /// checker and noise.
    #[arg(long, value_name = "W", default_value_t = 1.0)]
    pub omega: f32,
    /// The stripes' axis: x, y or z.
    #[arg(long, default_value = "x")]
    pub axis: String,
    /// The noise's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Points: .npy (N, 3) float32.
    #[arg(long, value_name = "Q.npy")]
    pub queries: PathBuf,
    /// Output: .npy (N, 4) float32.
    #[arg(long, value_name = "OUT.npy")]
    pub out: PathBuf,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

#[derive(clap::Args)]
pub struct MipmapArgs {
    /// Texture: image file (png, jpg, hdr, exr) or .npy (H, W, C).
    #[arg(long, value_name = "IMG")]
    pub texture: PathBuf,
    /// Directory for level_0.npy, level_1.npy, ... (made if missing).
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

pub fn parse_border(s: &str) -> Result<Vec4, Error> {
    let bad = || Error::UnknownName {
        what: "border color",
        got: s.to_string(),
        expected: "four comma-separated numbers R,G,B,A, e.g. 0,0,0,1",
    };
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    if v.len() != 4 {
        return Err(bad());
    }
    Ok(Vec4::from_slice(&v))
}

pub fn parse_viewport(s: &str) -> Result<texsample::Viewport, Error> {
    let bad = || Error::UnknownName {
        what: "viewport",
        got: s.to_string(),
        expected: "W,H in pixels, e.g. 1920,1080",
    };
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [w, h] if w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0 => Ok(texsample::Viewport {
            width: w,
            height: h,
        }),
        _ => Err(bad()),
    }
}

/// `--backend`, parsed before any file is touched.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    Cpu,
    Gpu,
    Auto,
}

impl std::str::FromStr for BackendChoice {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            "auto" => Ok(BackendChoice::Auto),
            other => Err(Error::UnknownName {
                what: "backend",
                got: other.to_string(),
                expected: "cpu, gpu or auto",
            }),
        }
    }
}

/// The backend `--backend` names: `auto` takes a hardware GPU when there is one, else the CPU
/// (a software GPU is slower than the CPU backend).
pub fn choose_backend(choice: BackendChoice) -> Result<AnyBackend, Error> {
    match choice {
        BackendChoice::Cpu => Ok(AnyBackend::Cpu(Cpu::new())),
        BackendChoice::Gpu => Ok(AnyBackend::Gpu(Gpu::new()?)),
        BackendChoice::Auto => match Gpu::new() {
            Ok(g) if !g.adapter().software => Ok(AnyBackend::Gpu(g)),
            Ok(g) => {
                eprintln!(
                    "auto: only a software GPU ({}) is present; the CPU backend is faster, using it",
                    g.adapter().name
                );
                Ok(AnyBackend::Cpu(Cpu::new()))
            }
            Err(_) => Ok(AnyBackend::Cpu(Cpu::new())),
        },
    }
}
