//! The one error type. Every message says what to change: caller mistakes are typed variants
//! with the numbers in them; device failures keep wgpu's error as their `source`.

mod problems;

pub use problems::{
    BoundsProblem, GradientProblem, MatrixProblem, PlanProblem, ProceduralProblem, SamplerProblem,
    SceneProblem, TextureProblem,
};
use std::fmt;
use std::sync::Arc;

/// Everything that can go wrong, as a typed value. `Display` gives a one-line message that tells
/// the user what to change.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A texture with zero width, height or depth.
    ZeroSize {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
        /// The depth given (1 for 1D and 2D textures).
        depth: u32,
    },
    /// Texel data whose length does not match `width * height * depth * channels`.
    DataLength {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
        /// The depth given (1 for 1D and 2D textures).
        depth: u32,
        /// Values per texel the constructor expects.
        channels: usize,
        /// `width * height * depth * channels`.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A texture larger than this library or the device allows.
    TooLarge {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
        /// The depth given (1 for 1D and 2D textures).
        depth: u32,
        /// The largest side allowed.
        max: u32,
        /// Who sets the limit: texsample, or the GPU.
        limit: &'static str,
    },
    /// A mip level handed in whose size or format is not the one its place in the chain needs
    /// (level k of a `w x h (x d)` base: `max(1, side >> k)` per axis, the base's format), or a
    /// chain of more levels than down to 1x1(x1), or of none.
    MipLevel {
        /// The level's index (0: the base).
        level: usize,
        /// The size it must have, width, height, depth (1 for 2D and cube levels; `[0, 0, 0]`:
        /// there must be no such level).
        expected: [u32; 3],
        /// Its size.
        got: [u32; 3],
        /// The base's format.
        format: crate::Format,
        /// Its format.
        got_format: crate::Format,
    },
    /// An output slice whose length does not match the queries.
    OutputLength {
        /// `queries * channels`.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// Two inputs that must have one element each per query do not (view directions and
    /// normals, say).
    InputLength {
        /// What there are too many or too few of.
        what: &'static str,
        /// One per query: the queries.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A texture matrix that is not finite or not affine.
    BadMatrix(MatrixProblem),
    /// A sampler setting out of range (which one, and the value given).
    BadSampler(SamplerProblem),
    /// Textures that do not fit together (cube faces of different sizes, say).
    BadTexture(TextureProblem),
    /// Upstream gradients that cannot be differentiated through (NaN or infinite values):
    /// the first one's index, query and value.
    BadGradient(GradientProblem),
    /// A bounding box that cannot map positions into [0, 1]^3 (not finite, max below min,
    /// extent out of f32's range).
    BadBounds(BoundsProblem),
    /// Procedural texture parameters out of range (frequency, direction).
    BadProcedural(ProceduralProblem),
    /// A name (wrap mode, filter, backend) that is not known.
    UnknownName {
        /// What was being named (wrap mode, filter, backend, border color).
        what: &'static str,
        /// The name given.
        got: String,
        /// The names that are known.
        expected: &'static str,
    },
    /// No GPU adapter (hardware or software) could be opened.
    NoAdapter(String),
    /// An error budget that no candidate of a [`Planner`](crate::Planner) meets on the
    /// queries it measured (sample or held-out).
    Budget {
        /// The metric: "max" or "rms".
        metric: &'static str,
        /// The budget asked for.
        budget: f64,
        /// The smallest error a candidate reached on both the sample and the held-out queries.
        best: f64,
        /// That candidate, in words.
        best_variant: String,
    },
    /// A plan that cannot be made (a bad budget, too few queries) or does not fit the call it
    /// is applied to (another texture, a bad file).
    BadPlan(PlanProblem),
    /// A scene file that cannot be rendered (a TOML error, an unknown texture name, a bad
    /// size).
    BadScene(SceneProblem),
    /// The GPU failed (out of memory, device lost, an error inside wgpu), with wgpu's error as
    /// the source where it gave one.
    Gpu(GpuError),
    /// A caller's GPU buffer smaller than a recorded call needs.
    BufferTooSmall {
        /// Which buffer: "query", "result", "vertex", "uv".
        buffer: &'static str,
        /// Bytes it needs.
        needed: u64,
        /// Bytes it has.
        got: u64,
        /// The queries (or triangles) it was to hold.
        count: u64,
    },
    /// A caller's GPU buffer larger than one binding of this device may be.
    BufferTooLarge {
        /// Which buffer.
        buffer: &'static str,
        /// Bytes it needs bound at once.
        needed: u64,
        /// This device's limit (`max_storage_buffer_binding_size`).
        max: u64,
    },
    /// A caller's GPU buffer made without a usage a recorded call needs.
    BufferUsage {
        /// Which buffer.
        buffer: &'static str,
        /// The usage it lacks, as wgpu names it.
        missing: &'static str,
    },
    /// A texture or query buffer was made by another backend: the other one of an `AnyBackend`,
    /// or another GPU context.
    WrongDevice,
    /// An image file could not be read, decoded or written.
    Image {
        /// What was being done, with the file's name.
        what: String,
        /// The image crate's error: [`std::error::Error::source`] gives it.
        source: Cause,
    },
    /// A file could not be read or written (or the CPU's threads not started).
    Io {
        /// What was being done, with the file's name.
        what: String,
        /// The I/O error: [`std::error::Error::source`] gives it.
        source: Cause,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::ZeroSize {
                width,
                height,
                depth,
            } => write!(
                f,
                "texture is {}: every side must be at least 1",
                dims(*width, *height, *depth)
            ),
            Error::DataLength {
                width,
                height,
                depth,
                channels,
                expected,
                got,
            } => write!(
                f,
                "texel data has {got} values, but a {} texture with {channels} \
                 channel(s) needs exactly {expected}: pass {expected} values or fix the size",
                dims(*width, *height, *depth)
            ),
            Error::TooLarge {
                width,
                height,
                depth,
                max,
                limit,
            } => write!(
                f,
                "texture is {}, but {limit} allows at most {max} texels per side: \
                 downscale it or split it into tiles",
                dims(*width, *height, *depth)
            ),
            Error::OutputLength { expected, got } => write!(
                f,
                "output slice holds {got} floats, but the queries need {expected} \
                 (queries x channels): pass a slice of length {expected}"
            ),
            Error::MipLevel {
                level,
                expected,
                got,
                format,
                got_format,
            } => {
                let size = |s: &[u32; 3]| {
                    if s[2] == 1 {
                        format!("{}x{}", s[0], s[1])
                    } else {
                        format!("{}x{}x{}", s[0], s[1], s[2])
                    }
                };
                if *expected == [0, 0, 0] {
                    write!(
                        f,
                        "mip level {level} ({}) is past the last (1x1) level: give at most {level} levels",
                        size(got)
                    )
                } else {
                    write!(
                        f,
                        "mip level {level} is {} {}: it must be {} {} (max(1, side >> {level}) per axis, the base's format)",
                        size(got),
                        got_format.name(),
                        size(expected),
                        format.name()
                    )
                }
            }
            Error::InputLength {
                what,
                expected,
                got,
            } => write!(
                f,
                "{got} {what} for {expected} queries: give one per query"
            ),
            Error::BadMatrix(p) => write!(f, "{p}"),
            Error::BadSampler(p) => write!(f, "{p}"),
            Error::BadTexture(p) => write!(f, "{p}"),
            Error::BadBounds(p) => write!(f, "{p}"),
            Error::BadGradient(p) => write!(f, "{p}"),
            Error::BadProcedural(p) => write!(f, "{p}"),
            Error::UnknownName {
                what,
                got,
                expected,
            } => write!(f, "unknown {what} '{got}': use {expected}"),
            Error::NoAdapter(msg) => write!(
                f,
                "no GPU adapter: {msg}. Install a Vulkan driver (for software rendering: \
                 apt-get install mesa-vulkan-drivers libvulkan1) or use the CPU backend"
            ),
            Error::Budget {
                metric,
                budget,
                best,
                best_variant,
            } => write!(
                f,
                "no candidate keeps the {metric} error within {budget:.2e}: the best reachable \
                 is {best:.2e} ({best_variant}); give a budget of at least {:.2e}",
                // 1% up: the three digits shown never fall below the best.
                best * 1.01
            ),
            Error::BadPlan(p) => write!(f, "bad plan: {p}"),
            Error::BadScene(p) => write!(f, "bad scene: {p}"),
            Error::Gpu(e) => write!(f, "{e}"),
            Error::BufferTooSmall {
                buffer,
                needed,
                got,
                count,
            } => write!(
                f,
                "the {buffer} buffer needs {needed} bytes for {count} queries but has {got}: \
                 make it at least {needed} bytes, or record fewer"
            ),
            Error::BufferTooLarge {
                buffer,
                needed,
                max,
            } => write!(
                f,
                "the {buffer} buffer must be bound whole, {needed} bytes, but this GPU binds at \
                 most {max}: split the call"
            ),
            Error::BufferUsage { buffer, missing } => write!(
                f,
                "the {buffer} buffer lacks BufferUsages::{missing}: create it with that usage"
            ),
            Error::WrongDevice => f.write_str(
                "the texture belongs to another backend (the CPU's, or another GPU context): upload it with the backend that samples",
            ),
            Error::Image { what, source } => write!(f, "image: {what}: {source}"),
            Error::Io { what, source } => write!(f, "{what}: {source}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Gpu(e) => Some(e),
            Error::Io { source, .. } | Error::Image { source, .. } => Some(&*source.0),
            _ => None,
        }
    }
}

impl Error {
    /// [`Error::Io`]: `what` was being done (name the file) when `source` happened.
    pub fn io(what: impl Into<String>, source: std::io::Error) -> Error {
        Error::Io {
            what: what.into(),
            source: Cause(Arc::new(source)),
        }
    }

    /// [`Error::Image`]: `what` was being done (name the file) when `source` happened.
    pub fn image(what: impl Into<String>, source: image::ImageError) -> Error {
        Error::Image {
            what: what.into(),
            source: Cause(Arc::new(source)),
        }
    }
}

/// The error underneath an [`Error::Io`] or [`Error::Image`], kept as its `source()`: shared
/// (so that [`Error`] stays `Clone`), equal when it says the same.
#[derive(Clone)]
pub struct Cause(Arc<dyn std::error::Error + Send + Sync + 'static>);

impl std::fmt::Debug for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(&self.0, f)
    }
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Display::fmt(&self.0, f)
    }
}

impl PartialEq for Cause {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}

/// What the GPU failed at, with wgpu's error as the source where wgpu gave one.
#[derive(Debug, Clone)]
pub struct GpuError {
    during: String,
    source: Option<Arc<dyn std::error::Error + Send + Sync + 'static>>,
}

impl GpuError {
    /// A failure with no wgpu error behind it (a dropped callback, a lost device).
    pub(crate) fn new(during: impl Into<String>) -> Self {
        GpuError {
            during: during.into(),
            source: None,
        }
    }

    /// A failure while `during`, caused by `source`.
    pub(crate) fn wgpu(
        during: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        GpuError {
            during: during.into(),
            source: Some(Arc::new(source)),
        }
    }

    /// This failure, with later ones of the same call named after it.
    pub(crate) fn and_more(mut self, more: Vec<GpuError>) -> Self {
        for m in more {
            self.during = format!("{}; then {m}", self.during);
        }
        self
    }

    /// What the GPU was doing.
    pub fn during(&self) -> &str {
        &self.during
    }
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Some(s) = &self.source else {
            return write!(f, "GPU error: {}", self.during);
        };
        // wgpu's message spans lines ("Validation Error\n\nCaused by: ..."): one line here.
        let text = s.to_string();
        let one_line: Vec<&str> = text.split_whitespace().collect();
        write!(f, "GPU error while {}: {}", self.during, one_line.join(" "))
    }
}

impl std::error::Error for GpuError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source
            .as_deref()
            .map(|s| s as &(dyn std::error::Error + 'static))
    }
}

/// Equal when they say the same (the source is compared by its message).
impl PartialEq for GpuError {
    fn eq(&self, other: &Self) -> bool {
        self.to_string() == other.to_string()
    }
}

/// `WxH`, or `WxHxD` for a volume.
fn dims(width: u32, height: u32, depth: u32) -> String {
    if depth == 1 {
        format!("{width}x{height}")
    } else {
        format!("{width}x{height}x{depth}")
    }
}
