//! The `texsample` command line: `texsample sample ...` samples a texture at a file of queries;
//! `texsample demo` (also what plain `cargo run --release` runs) shows both backends at work.

use clap::{Parser, Subcommand};
use glam::{Vec2, Vec4};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use texsample::{
    npy, Along, Backend, Cpu, Error, Filter, Gpu, Procedural, ProceduralKind, Sampler, Sampler3d,
    Texture1d, Texture2d, Texture3d, Wrap,
};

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
}

#[derive(clap::Args)]
struct SampleArgs {
    /// Texture: image file (png, jpg, hdr, exr) or .npy (H, W, C) for 2D; .npy (W, C) for 1D;
    /// .npy (D, H, W, C) for 3D.
    #[arg(long, value_name = "IMG")]
    texture: PathBuf,
    /// Queries: .npy (N, 2) float32 for 2D, (N, 1) for 1D, (N, 3) for 3D.
    #[arg(long, value_name = "Q.npy")]
    queries: PathBuf,
    /// Output: .npy (N, 4) or (N, 1) float32.
    #[arg(long, value_name = "OUT.npy")]
    out: PathBuf,
    /// nearest or linear.
    #[arg(long, default_value = "linear")]
    filter: String,
    /// Wrap mode on every axis: repeat, mirror, clamp or border.
    #[arg(long, value_name = "MODE", conflicts_with_all = ["wrap_u", "wrap_v", "wrap_w"])]
    wrap: Option<String>,
    /// Wrap mode across the width.
    #[arg(long, value_name = "MODE")]
    wrap_u: Option<String>,
    /// Wrap mode across the height (2D, 3D).
    #[arg(long, value_name = "MODE")]
    wrap_v: Option<String>,
    /// Wrap mode across the depth (3D).
    #[arg(long, value_name = "MODE")]
    wrap_w: Option<String>,
    /// Border color R,G,B,A (clamp to border, and non-finite queries).
    #[arg(long, value_name = "R,G,B,A", default_value = "0,0,0,0")]
    border: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    backend: String,
}

#[derive(clap::Args)]
struct BaryArgs {
    /// Triangles: .npy (M, 3, 6) float32.
    #[arg(long, value_name = "T.npy")]
    triangles: PathBuf,
    /// Queries: .npy (N, 3) float32 (pixel x, pixel y, triangle index).
    #[arg(long, value_name = "Q.npy")]
    queries: PathBuf,
    /// Framebuffer size in pixels.
    #[arg(long, value_name = "W,H")]
    viewport: String,
    /// Output: .npy (N, 7) float32.
    #[arg(long, value_name = "OUT.npy")]
    out: PathBuf,
    /// Screen-linear interpolation instead of perspective-correct.
    #[arg(long)]
    affine: bool,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    backend: String,
}

#[derive(clap::Args)]
struct CubeArgs {
    /// Six face images, comma-separated, in the order +X,-X,+Y,-Y,+Z,-Z.
    #[arg(
        long,
        value_name = "PX,NX,PY,NY,PZ,NZ",
        conflicts_with = "cross",
        required_unless_present = "cross"
    )]
    faces: Option<String>,
    /// One image in the horizontal-cross layout.
    #[arg(long, value_name = "IMG")]
    cross: Option<PathBuf>,
    /// Directions: .npy (N, 3) float32.
    #[arg(long, value_name = "D.npy")]
    dirs: PathBuf,
    /// Output: .npy (N, 4) float32.
    #[arg(long, value_name = "OUT.npy")]
    out: PathBuf,
    /// nearest or linear.
    #[arg(long, default_value = "linear")]
    filter: String,
    /// Filter across face edges (linear only).
    #[arg(long)]
    seamless: bool,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    backend: String,
}

#[derive(clap::Args)]
struct SphereArgs {
    /// Sphere-map image: png, jpg, hdr, exr, or .npy (H, W, C).
    #[arg(long, value_name = "IMG")]
    texture: PathBuf,
    /// Normals: .npy (N, 3) float32.
    #[arg(long, value_name = "N.npy")]
    normals: PathBuf,
    /// View directions, eye to point: .npy (N, 3) float32 (view-dependent form).
    #[arg(long, value_name = "V.npy")]
    view: Option<PathBuf>,
    /// Output: .npy (N, 4) or (N, 1) float32.
    #[arg(long, value_name = "OUT.npy")]
    out: PathBuf,
    /// nearest or linear.
    #[arg(long, default_value = "linear")]
    filter: String,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    backend: String,
}

#[derive(clap::Args)]
struct ProceduralArgs {
    /// stripes, checker or noise.
    #[arg(long)]
    kind: String,
    /// The frequency: stripes' omega (bright where sin(omega x) > 0), cells per unit for
    /// checker and noise.
    #[arg(long, value_name = "W", default_value_t = 1.0)]
    omega: f32,
    /// The stripes' axis: x, y or z.
    #[arg(long, default_value = "x")]
    axis: String,
    /// The noise's seed.
    #[arg(long, default_value_t = 0)]
    seed: u32,
    /// Points: .npy (N, 3) float32.
    #[arg(long, value_name = "Q.npy")]
    queries: PathBuf,
    /// Output: .npy (N, 4) float32.
    #[arg(long, value_name = "OUT.npy")]
    out: PathBuf,
    /// cpu, gpu, or auto (a hardware GPU if there is one, else the CPU).
    #[arg(long, default_value = "auto")]
    backend: String,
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
    let result = match cli.cmd {
        None => demo(Path::new("texsample-demo.png"), 1024),
        Some(Cmd::Demo { out, side }) => demo(&out, side),
        Some(Cmd::Sample(args)) => sample(args),
        Some(Cmd::Barycentric(args)) => barycentric(args),
        Some(Cmd::Spheremap(args)) => spheremap(args),
        Some(Cmd::Cube(args)) => cube(args),
        Some(Cmd::Procedural(args)) => procedural(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("texsample: {e}");
            ExitCode::FAILURE
        }
    }
}

fn parse_border(s: &str) -> Result<Vec4, Error> {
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

fn load_texture(path: &Path) -> Result<Texture2d, Error> {
    let is_npy = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    if is_npy {
        npy::read_texture(path)
    } else {
        Texture2d::open(path)
    }
}

enum Chosen {
    Cpu(Cpu),
    Gpu(Box<Gpu>),
}

/// `--backend`, parsed before any file is touched.
#[derive(Clone, Copy)]
enum BackendChoice {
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

fn choose_backend(choice: BackendChoice) -> Result<Chosen, Error> {
    match choice {
        BackendChoice::Cpu => Ok(Chosen::Cpu(Cpu::new())),
        BackendChoice::Gpu => Ok(Chosen::Gpu(Box::new(Gpu::new()?))),
        BackendChoice::Auto => match Gpu::new() {
            Ok(g) if !g.adapter().software => Ok(Chosen::Gpu(Box::new(g))),
            Ok(g) => {
                eprintln!(
                    "auto: only a software GPU ({}) is present; the CPU backend is faster, using it",
                    g.adapter().name
                );
                Ok(Chosen::Cpu(Cpu::new()))
            }
            Err(_) => Ok(Chosen::Cpu(Cpu::new())),
        },
    }
}

/// Uploads and samples; returns (results, seconds spent sampling incl. upload).
fn run_backend<B: Backend>(
    b: &B,
    tex: &Texture2d,
    s: &Sampler,
    q: &[Vec2],
) -> Result<(Vec<f32>, f64), Error> {
    let t = Instant::now();
    let prepared = b.upload_2d(tex)?;
    let mut out = vec![0.0f32; q.len() * tex.format().channels()];
    b.sample_2d_into(&prepared, s, q, &mut out)?;
    Ok((out, t.elapsed().as_secs_f64()))
}

/// Runs `f` on the chosen backend; returns its results and the backend's description.
macro_rules! on_backend {
    ($backend:expr, |$b:ident| $body:expr) => {
        match &$backend {
            Chosen::Cpu(c) => {
                let $b = c;
                ($body?, c.describe())
            }
            Chosen::Gpu(g) => {
                let $b = g.as_ref();
                ($body?, g.describe())
            }
        }
    };
}

fn sample_1d<B: Backend>(b: &B, t: &Texture1d, s: &Sampler, q: &[f32]) -> Result<Vec<Vec4>, Error> {
    b.sample_1d(&b.upload_1d(t)?, s, q)
}

fn sample_3d<B: Backend>(
    b: &B,
    t: &Texture3d,
    s: &Sampler3d,
    q: &[glam::Vec3],
) -> Result<Vec<Vec4>, Error> {
    b.sample_3d(&b.upload_3d(t)?, s, q)
}

/// Values of `channels` per result, from RGBA.
fn keep_channels(v: &[Vec4], channels: usize) -> Vec<f32> {
    if channels == 4 {
        v.iter().flat_map(|c| c.to_array()).collect()
    } else {
        v.iter().map(|c| c.x).collect()
    }
}

fn sample(a: SampleArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    // Check every argument before touching a file.
    let filter: Filter = a.filter.parse()?;
    let wrap_of = |axis: &Option<String>| -> Result<Wrap, Error> {
        a.wrap
            .as_deref()
            .or(axis.as_deref())
            .unwrap_or("repeat")
            .parse::<Wrap>()
    };
    let wraps = [
        wrap_of(&a.wrap_u)?,
        wrap_of(&a.wrap_v)?,
        wrap_of(&a.wrap_w)?,
    ];
    let border = parse_border(&a.border)?;
    let choice: BackendChoice = a.backend.parse()?;
    let (shape, q) = npy::read_f32(
        &a.queries,
        "queries",
        |s| s.len() == 2 && (1..=3).contains(&s[1]),
        "an (N, 2) float32 array of (u, v) for a 2D texture, (N, 1) for 1D or (N, 3) for 3D",
    )?;
    let dims = shape[1] as usize;
    let sampler = Sampler::new(filter, wraps[0])
        .with_wrap_v(wraps[1])
        .with_border(border);
    let (out, secs, name, channels, what) = match dims {
        2 => {
            let tex = load_texture(&a.texture)?;
            let queries: Vec<Vec2> = q.chunks_exact(2).map(Vec2::from_slice).collect();
            let backend = choose_backend(choice)?;
            let ((o, s), name) = on_backend!(backend, |b| run_backend(b, &tex, &sampler, &queries));
            let what = format!("{}x{} {}", tex.width(), tex.height(), tex.format().name());
            (o, s, name, tex.format().channels(), what)
        }
        1 => {
            let tex = npy::read_texture_1d(&a.texture)?;
            let backend = choose_backend(choice)?;
            let t = Instant::now();
            let (o, name) = on_backend!(backend, |b| sample_1d(b, &tex, &sampler, &q));
            let ch = tex.format().channels();
            let what = format!("1D {} {}", tex.width(), tex.format().name());
            (
                keep_channels(&o, ch),
                t.elapsed().as_secs_f64(),
                name,
                ch,
                what,
            )
        }
        _ => {
            let tex = npy::read_texture_3d(&a.texture)?;
            let mut s3 = Sampler3d::new(filter, wraps[0]).with_border(border);
            s3.wrap = wraps;
            let queries: Vec<glam::Vec3> = q.chunks_exact(3).map(glam::Vec3::from_slice).collect();
            let backend = choose_backend(choice)?;
            let t = Instant::now();
            let (o, name) = on_backend!(backend, |b| sample_3d(b, &tex, &s3, &queries));
            let ch = tex.format().channels();
            let what = format!(
                "{}x{}x{} {}",
                tex.width(),
                tex.height(),
                tex.depth(),
                tex.format().name()
            );
            (
                keep_channels(&o, ch),
                t.elapsed().as_secs_f64(),
                name,
                ch,
                what,
            )
        }
    };
    let n = out.len() / channels;
    npy::write_f32(&a.out, &out, channels)?;
    eprintln!("backend: {name}");
    eprintln!("texture: {what}; queries: N = {n}");
    eprintln!(
        "sampling: {secs:.6} s ({:.1} M queries/s, texture upload included); total: {:.6} s",
        n as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn procedural(a: ProceduralArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let kind: ProceduralKind = a.kind.parse()?;
    let along: Along = a.axis.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let p = match kind {
        ProceduralKind::Stripes => Procedural::stripes(a.omega, along),
        ProceduralKind::Checker => Procedural::checker(a.omega),
        ProceduralKind::Noise => Procedural::noise(a.omega, a.seed),
    };
    p.validate()?;
    let points = read_vec3s(&a.queries, "points")?;
    let backend = choose_backend(choice)?;
    let t1 = Instant::now();
    let (out, name) = on_backend!(backend, |b| b.procedural(&p, &points));
    let secs = t1.elapsed().as_secs_f64();
    npy::write_f32(&a.out, &keep_channels(&out, 4), 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "procedural: {} (frequency {}); points: N = {}",
        kind.name(),
        a.omega,
        points.len()
    );
    eprintln!(
        "evaluation: {secs:.6} s ({:.1} M points/s); total: {:.6} s",
        points.len() as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A 1024x1024 texture: a smooth color field with a fine checker on top.
fn demo_texture() -> Result<Texture2d, Error> {
    let n = 1024u32;
    let mut bytes = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = (x as f32 / n as f32, y as f32 / n as f32);
            let check = if ((x / 32) + (y / 32)) % 2 == 0 {
                1.0
            } else {
                0.75
            };
            let r = (0.5 + 0.5 * (std::f32::consts::TAU * u).sin()) * check;
            let g = (0.5 + 0.5 * (std::f32::consts::TAU * v * 2.0).cos()) * check;
            let b = (u * v) * check;
            for c in [r, g, b, 1.0] {
                bytes.push((c * 255.0).round().clamp(0.0, 255.0) as u8);
            }
        }
    }
    Texture2d::from_rgba8(n, n, &bytes)
}

/// A rotated, scaled raster grid, as a render produces.
fn demo_queries(side: u32) -> Vec<Vec2> {
    let (s, c) = (0.5f32.sin(), 0.5f32.cos());
    let mut q = Vec::with_capacity((side * side) as usize);
    for y in 0..side {
        for x in 0..side {
            let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5) / side as f32 - 0.5;
            let r = Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y) * 1.6 + 0.5;
            q.push(r);
        }
    }
    q
}

fn time_backend<B: Backend>(
    b: &B,
    tex: &Texture2d,
    s: &Sampler,
    q: &[Vec2],
) -> Result<(Vec<f32>, f64), Error> {
    let prepared = b.upload_2d(tex)?;
    let mut out = vec![0.0f32; q.len() * 4];
    b.sample_2d_into(&prepared, s, q, &mut out)?; // warm-up: pipeline compile, buffers
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        b.sample_2d_into(&prepared, s, q, &mut out)?;
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok((out, best))
}

fn demo(out_path: &Path, side: u32) -> Result<(), Error> {
    let side = side.clamp(1, 8192);
    let tex = demo_texture()?;
    let queries = demo_queries(side);
    let sampler = Sampler::new(Filter::Linear, Wrap::Mirror);
    println!(
        "texsample demo: {}x{} rgba8unorm texture, {} queries (rotated grid), linear filter, mirror wrap",
        tex.width(),
        tex.height(),
        queries.len()
    );
    let cpu = Cpu::new();
    let (cpu_out, cpu_s) = time_backend(&cpu, &tex, &sampler, &queries)?;
    let mq = |s: f64| queries.len() as f64 / s / 1e6;
    println!(
        "  {:<60} {:>8.1} M queries/s  (best of 3: {:.4} s)",
        cpu.describe(),
        mq(cpu_s),
        cpu_s
    );
    match Gpu::new() {
        Ok(gpu) => {
            let (gpu_out, gpu_s) = time_backend(&gpu, &tex, &sampler, &queries)?;
            println!(
                "  {:<60} {:>8.1} M queries/s  (best of 3: {:.4} s, upload + compute + download)",
                gpu.describe(),
                mq(gpu_s),
                gpu_s
            );
            let diff = cpu_out
                .iter()
                .zip(&gpu_out)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
            println!("  largest |gpu - cpu| over all channels: {diff:e}");
        }
        Err(e) => println!("  gpu: not run ({e})"),
    }
    let img = image::RgbaImage::from_fn(side, side, |x, y| {
        let i = ((y * side + x) * 4) as usize;
        let px = |c: f32| (c * 255.0).round().clamp(0.0, 255.0) as u8;
        image::Rgba([
            px(cpu_out[i]),
            px(cpu_out[i + 1]),
            px(cpu_out[i + 2]),
            px(cpu_out[i + 3]),
        ])
    });
    img.save(out_path)
        .map_err(|e| Error::Io(format!("cannot write '{}': {e}", out_path.display())))?;
    println!("  wrote {}", out_path.display());
    Ok(())
}

fn parse_viewport(s: &str) -> Result<texsample::Viewport, Error> {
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

fn barycentric(a: BaryArgs) -> Result<(), Error> {
    use texsample::{BaryQuery, Interpolation, Vertex};
    let t0 = Instant::now();
    let viewport = parse_viewport(&a.viewport)?;
    let choice: BackendChoice = a.backend.parse()?;
    let interp = if a.affine {
        Interpolation::Affine
    } else {
        Interpolation::Perspective
    };
    let (_, t) = npy::read_f32(
        &a.triangles,
        "triangles",
        |s| s.len() == 3 && s[1] == 3 && s[2] == 6,
        "an (M, 3, 6) float32 array: per vertex x, y, z, w, u, v",
    )?;
    let (_, q) = npy::read_f32(
        &a.queries,
        "queries",
        |s| s.len() == 2 && s[1] == 3,
        "an (N, 3) float32 array: pixel x, pixel y, triangle index",
    )?;
    let tris: Vec<texsample::Triangle> = t
        .chunks_exact(18)
        .map(|c| {
            [0, 1, 2].map(|k| {
                let v = &c[k * 6..k * 6 + 6];
                Vertex {
                    clip: Vec4::from_slice(&v[..4]),
                    uv: Vec2::new(v[4], v[5]),
                }
            })
        })
        .collect();
    // A triangle index that is not a whole number in range reads as "no such triangle".
    let queries: Vec<BaryQuery> = q
        .chunks_exact(3)
        .map(|c| {
            let i = c[2];
            let tri = if i >= 0.0 && i.fract() == 0.0 && i < u32::MAX as f32 {
                i as u32
            } else {
                u32::MAX
            };
            BaryQuery {
                p: Vec2::new(c[0], c[1]),
                tri,
            }
        })
        .collect();
    let backend = choose_backend(choice)?;
    let t1 = Instant::now();
    let (res, name) = match backend {
        Chosen::Cpu(c) => (
            c.barycentric(&tris, viewport, &queries, interp)?,
            c.describe(),
        ),
        Chosen::Gpu(g) => (
            g.barycentric(&tris, viewport, &queries, interp)?,
            g.describe(),
        ),
    };
    let secs = t1.elapsed().as_secs_f64();
    let out: Vec<f32> = res
        .iter()
        .flat_map(|r| {
            [
                r.b.x,
                r.b.y,
                r.b.z,
                r.uv.x,
                r.uv.y,
                r.valid() as u32 as f32,
                r.status as u32 as f32,
            ]
        })
        .collect();
    npy::write_f32(&a.out, &out, 7)?;
    eprintln!("backend: {name}");
    eprintln!(
        "triangles: M = {}; queries: N = {}; {interp:?}",
        tris.len(),
        queries.len()
    );
    eprintln!(
        "computing: {secs:.6} s ({:.1} M queries/s); total: {:.6} s",
        queries.len() as f64 / secs / 1e6,
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn read_vec3s(path: &Path, what: &str) -> Result<Vec<glam::Vec3>, Error> {
    let (_, v) = npy::read_f32(
        path,
        what,
        |s| s.len() == 2 && s[1] == 3,
        "an (N, 3) float32 array",
    )?;
    Ok(v.chunks_exact(3).map(glam::Vec3::from_slice).collect())
}

/// Sphere-map uv, then a clamped 2D lookup, on one backend.
/// Sphere-map lookup on one backend: (N, 4) values, one-channel maps as (r, 0, 0, 1).
fn sphere_lookup<B: Backend>(
    b: &B,
    tex: &Texture2d,
    filter: Filter,
    normals: &[glam::Vec3],
    views: Option<&[glam::Vec3]>,
) -> Result<Vec<f32>, Error> {
    let prepared = b.upload_2d(tex)?;
    let v = b.sphere_lookup(&prepared, filter, normals, views)?;
    Ok(v.iter().flat_map(|c| c.to_array()).collect())
}

fn spheremap(a: SphereArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let tex = load_texture(&a.texture)?;
    let normals = read_vec3s(&a.normals, "normals")?;
    let views = match &a.view {
        Some(p) => Some(read_vec3s(p, "view directions")?),
        None => None,
    };
    if let Some(v) = &views {
        if v.len() != normals.len() {
            return Err(Error::Npy(format!(
                "{} view directions for {} normals: give one view direction per normal",
                v.len(),
                normals.len()
            )));
        }
    }
    let backend = choose_backend(choice)?;
    let t1 = Instant::now();
    let (out, name) = match backend {
        Chosen::Cpu(c) => (
            sphere_lookup(&c, &tex, filter, &normals, views.as_deref())?,
            c.describe(),
        ),
        Chosen::Gpu(g) => (
            sphere_lookup(g.as_ref(), &tex, filter, &normals, views.as_deref())?,
            g.describe(),
        ),
    };
    let secs = t1.elapsed().as_secs_f64();
    npy::write_f32(&a.out, &out, 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "normals: N = {}; {}",
        normals.len(),
        if views.is_some() {
            "view-dependent"
        } else {
            "parallel view"
        }
    );
    eprintln!(
        "sampling: {secs:.6} s; total: {:.6} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn cube_lookup<B: Backend>(
    b: &B,
    cube: &texsample::TextureCube,
    filter: Filter,
    seamless: bool,
    dirs: &[glam::Vec3],
) -> Result<Vec<Vec4>, Error> {
    let c = b.upload_cube(cube)?;
    b.sample_cube(&c, filter, seamless, Vec4::ZERO, dirs)
}

fn cube(a: CubeArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let filter: Filter = a.filter.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let cube = match (&a.faces, &a.cross) {
        (Some(list), _) => {
            let paths: Vec<&str> = list.split(',').map(str::trim).collect();
            if paths.len() != 6 {
                return Err(Error::UnknownName {
                    what: "face list",
                    got: list.clone(),
                    expected: "six comma-separated images, +X,-X,+Y,-Y,+Z,-Z",
                });
            }
            let faces: Vec<Texture2d> = paths
                .iter()
                .map(|p| load_texture(Path::new(p)))
                .collect::<Result<_, _>>()?;
            texsample::TextureCube::from_faces(faces.try_into().expect("six faces"))?
        }
        (None, Some(p)) => texsample::TextureCube::from_cross(&load_texture(p)?)?,
        (None, None) => unreachable!("clap requires --faces or --cross"),
    };
    let dirs = read_vec3s(&a.dirs, "directions")?;
    let backend = choose_backend(choice)?;
    let t1 = Instant::now();
    let (out, name) = match backend {
        Chosen::Cpu(c) => (
            cube_lookup(&c, &cube, filter, a.seamless, &dirs)?,
            c.describe(),
        ),
        Chosen::Gpu(g) => (
            cube_lookup(g.as_ref(), &cube, filter, a.seamless, &dirs)?,
            g.describe(),
        ),
    };
    let secs = t1.elapsed().as_secs_f64();
    let flat: Vec<f32> = out.iter().flat_map(|c| c.to_array()).collect();
    npy::write_f32(&a.out, &flat, 4)?;
    eprintln!("backend: {name}");
    eprintln!(
        "cube: {}x{} faces, {}; directions: N = {}",
        cube.size(),
        cube.size(),
        cube.format().name(),
        dirs.len()
    );
    eprintln!(
        "sampling: {secs:.6} s; total: {:.6} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
