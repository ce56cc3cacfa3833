//! The `texsample` command line: one module per subcommand, on the library's public API only.
//! `texsample sample ...` samples a texture at a file of queries; `texsample demo` (also what
//! plain `cargo run --release` runs) shows both backends at work.

mod args;
mod backward;
mod barycentric;
mod cube;
mod demo;
mod io;
mod latlong;
mod mipmap;
mod npy;
mod plan;
mod procedural;
mod render;
mod sample;
mod spheremap;

use args::{
    BackwardArgs, BaryArgs, CubeArgs, LatlongArgs, MipmapArgs, PlanArgs, ProceduralArgs,
    RenderArgs, SampleArgs, SphereArgs,
};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What the command line can fail at: the library's errors, its own .npy files, and options
/// that do not go together.
#[derive(Debug)]
pub enum Error {
    /// The library's (its message says what to change).
    Lib(texsample::Error),
    /// Not a .npy file, or one with the wrong shape or dtype.
    Npy(String),
    /// Options or inputs that do not go together (the message says which to give).
    Usage(String),
}

impl From<texsample::Error> for Error {
    fn from(e: texsample::Error) -> Self {
        Error::Lib(e)
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Lib(e) => write!(f, "{e}"),
            Error::Npy(msg) | Error::Usage(msg) => f.write_str(msg),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Lib(e) => Some(e),
            Error::Npy(_) | Error::Usage(_) => None,
        }
    }
}

#[derive(Parser)]
#[command(
    name = "texsample",
    version,
    about = "Bulk texture queries on the GPU (wgpu) or the CPU, with the same math on both.",
    after_help = "With no command, runs `texsample demo`."
)]
struct Cli {
    #[command(subcommand)]
    cmd: Option<Cmd>,
    /// How 8-bit image files (PNG, JPEG) are read: auto (color images sRGB-encoded, stored as
    /// rgba8unorm-srgb and sampled in linear light; gray images linear), srgb, or linear (the
    /// bytes as values, rgba8unorm). .npy, HDR and EXR are always linear.
    #[arg(long, global = true, default_value = "auto", value_name = "SPACE")]
    color: String,
}

#[derive(Subcommand)]
enum Cmd {
    /// Sample a 1D, 2D or 3D texture at queries; the queries' shape says which.
    ///
    /// 2D: IMG is a png, jpg, hdr or exr file, or a .npy (H, W, C); Q.npy is (N, 2) (u, v).
    /// 1D: IMG is a .npy (W, C); Q.npy is (N, 1) (u). 3D: IMG is a .npy (D, H, W, C) (slice
    /// z = 0 first); Q.npy is (N, 3) (u, v, w). Arrays are float32 or uint8, C in {1, 4}
    /// (a 2D array may leave the channel axis out for C = 1). OUT.npy: (N, 4) float32, or
    /// (N, 1) for one channel.
    Sample(SampleArgs),
    /// Evaluate a procedural texture at 3D points (no texture memory).
    ///
    /// stripes: (1,1,1,1) where sin(omega x) > 0, else (0.1,0.1,0.1,1), x the coordinate on
    /// --axis, decided exactly for any |x|. checker: white/0.1 gray cubes of side 1/omega.
    /// noise: value noise from 0 to 1 with smoothstep blending, omega cells per unit, period
    /// 256 cells. Q.npy: (N, 3) float32. OUT.npy: (N, 4) float32. NaN/Inf points read 0,0,0,0.
    Procedural(ProceduralArgs),
    /// Perspective-correct (or affine) barycentrics and interpolated uv for pixels.
    ///
    /// T.npy: (M, 3, 6) float32, per vertex clip-space x, y, z, w, then u, v.
    /// Q.npy: (N, 3) float32: pixel x, pixel y (y down), triangle index (a whole number).
    /// Clip space maps to pixels as WebGPU does: px = (x/w + 1)/2 W, py = (1 - y/w)/2 H.
    /// OUT.npy: (N, 7) float32: b0, b1, b2, u, v, valid (1 inside, 0 not), reason
    /// (0 inside, 1 outside: extrapolated values, 2 degenerate triangle, 3 behind the eye,
    /// 4 NaN/Inf input, 5 no such triangle; 2 to 5 come with zeros).
    Barycentric(BaryArgs),
    /// Cube-map lookup by direction.
    ///
    /// Faces: six images (png, jpg, hdr, exr, or .npy (S, S, C)) in the order +X,-X,+Y,-Y,+Z,-Z,
    /// or one horizontal cross (4S x 3S: +Y above +Z; -X, +Z, +X, -Z in a row; -Y below +Z).
    /// D.npy: (N, 3) float32 directions (need not be normalized). OUT.npy: (N, 4) float32, alpha
    /// from the texture. Zero or NaN/Inf directions read 0,0,0,0.
    Cube(CubeArgs),
    /// Sphere-map lookup: normals (and, for the view-dependent form, view directions) to colors.
    ///
    /// IMG: png, jpg, hdr or exr file, or a .npy (H, W, C) float32/uint8 array, C in {1, 4}.
    /// N.npy, V.npy: (N, 3) float32. OUT.npy: (N, 4) float32, alpha from the texture
    /// (one-channel maps give (r, 0, 0, 1)).
    /// Without --view: uv = ((1 + nx)/2, (1 + ny)/2). With it: OpenGL's sphere map of the view
    /// direction (eye to point) reflected about the normal. Inputs are normalized first; the
    /// singular reflection and zero/NaN inputs read the map's center.
    Spheremap(SphereArgs),
    /// Latitude-longitude (equirectangular) panorama lookup by direction.
    ///
    /// PANO: png, jpg, hdr or exr file, or a .npy (H, W, C) float32/uint8 array, C in {1, 4};
    /// row 0 is +y. D.npy: (N, 3) float32 directions (need not be normalized). OUT.npy: (N, 4)
    /// float32 (one-channel panoramas give (r, 0, 0, 1)). u = atan2(z, x) / (2 pi) + 1/2,
    /// v = acos(y / |d|) / pi, computed in f64 on the host for both backends; repeat in u (the
    /// seam filtered across), clamp in v. Zero or NaN/Inf directions read 0,0,0,0.
    Latlong(LatlongArgs),
    /// Write the mip chain of a 2D texture: levels down to 1x1, each max(1, W >> k) x
    /// max(1, H >> k), made from the one above by the area-weighted box filter (exact area
    /// weights for odd sides) and stored in the texture's format (8-bit levels rounded to a step).
    ///
    /// IMG: png, jpg, hdr or exr file, or a .npy (H, W, C) float32/uint8 array, C in {1, 4}.
    /// DIR/level_K.npy: (H_k, W_k, C) float32, the stored values (8-bit: step / 255).
    Mipmap(MipmapArgs),
    /// Plan a 2D lookup under an error budget: measure every variant (storage rgba32float,
    /// rgba16float, rgba8unorm, or r32float/r8unorm for one channel; a coarser mip level as the
    /// stored base; nearest or bilinear with 8- or 24-bit weights; CPU or GPU) on the queries,
    /// print the table (closed-form bound, error on the sample and on held-out queries against
    /// the f64 bilinear lookup of the texture as given, Mq/s, bytes) and write the fastest
    /// within the budget as JSON, for `texsample sample --plan`.
    Plan(PlanArgs),
    /// Render a scene file (TOML: textures, objects with materials, camera, image size): rays
    /// cast on the CPU, every material's queries gathered into one bulk lookup, an 8-bit PNG
    /// written (1 sample a pixel, footprints on: 2D materials trilinear anisotropic up to 16).
    /// With --max-error, each material's lookup is planned: every candidate (filtering, samples
    /// a pixel, format, weight bits, stored level, backend) renders the material's pixels, its
    /// RGB error is measured against the reference render (32 x 32 rays a pixel, f64 lookups;
    /// three pixels in four to choose, every fourth held out), and of those within budget the
    /// ones within the tie tolerance of the fastest count as equally fast: the fewest bytes
    /// wins, then the smallest error.
    Render(RenderArgs),
    /// The backward pass of a 2D or 3D lookup: for upstream gradients G (one per query and channel)
    /// of the lookup's results, the texel gradient dL/dtexel = sum over queries of weight * g
    /// (summed in 64-bit fixed point: the same bits on every backend and run) and, with
    /// --out-queries, the coordinate gradient d/d(u, v) of sum_c g_c value_c (bilinear's
    /// right-sided derivative at texel boundaries; zero for nearest and non-finite queries).
    ///
    /// 2D: IMG is a png, jpg, hdr or exr file, or a .npy (H, W, C) float32/uint8 array, C in
    /// {1, 4}; Q.npy (N, 2) float32; DT.npy (H, W, C) float32 (gradient per unit of the decoded
    /// texel value); DQ.npy (N, 2). 3D (trilinear): IMG a .npy (D, H, W, C); Q.npy (N, 3);
    /// DT.npy (D, H, W, C); DQ.npy (N, 3). G.npy: (N, C) float32.
    Backward(BackwardArgs),
    /// Make a texture and queries in memory, sample on both backends, write a PNG of the
    /// result, print each backend's throughput and their largest difference.
    Demo {
        /// Where to write the PNG.
        #[arg(long, default_value = "texsample-demo.png")]
        out: PathBuf,
        /// Side of the square query grid (side x side queries).
        #[arg(long, default_value_t = 1024)]
        side: u32,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.color.parse::<texsample::ColorSpace>() {
        Ok(space) => {
            io::set_color_space(space);
            run(cli.cmd)
        }
        Err(e) => Err(e.into()),
    };
    finish(result)
}

fn run(cmd: Option<Cmd>) -> Result<(), Error> {
    match cmd {
        None => demo::demo(Path::new("texsample-demo.png"), 1024),
        Some(Cmd::Demo { out, side }) => demo::demo(&out, side),
        Some(Cmd::Sample(args)) => sample::sample(args),
        Some(Cmd::Barycentric(args)) => barycentric::barycentric(args),
        Some(Cmd::Spheremap(args)) => spheremap::spheremap(args),
        Some(Cmd::Latlong(args)) => latlong::latlong(args),
        Some(Cmd::Cube(args)) => cube::cube(args),
        Some(Cmd::Procedural(args)) => procedural::procedural(args),
        Some(Cmd::Mipmap(args)) => mipmap::mipmap(args),
        Some(Cmd::Plan(args)) => plan::plan(args),
        Some(Cmd::Render(args)) => render::render(args),
        Some(Cmd::Backward(args)) => backward::backward(args),
    }
}

fn finish(result: Result<(), Error>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("texsample: {e}");
            ExitCode::FAILURE
        }
    }
}
