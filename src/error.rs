//! The one error type. Every message says what to change.

use std::fmt;

/// Everything that can go wrong, as a typed value. `Display` gives a one-line message that tells
/// the user what to change.
#[derive(Debug, Clone, PartialEq)]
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
    /// An output slice whose length does not match the queries.
    OutputLength {
        /// `queries * channels`.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A texture matrix that is not finite or not affine.
    BadMatrix(String),
    /// A sampler setting out of range.
    BadSampler(String),
    /// Textures that do not fit together (cube faces of different sizes, say).
    BadTexture(String),
    /// A bounding box that cannot map positions into [0, 1]^3 (not finite, max below min,
    /// extent out of f32's range).
    BadBounds(String),
    /// Procedural texture parameters out of range (frequency, direction).
    BadProcedural(String),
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
    /// The GPU reported an error (out of memory, device lost, validation).
    Gpu(String),
    /// A texture or query buffer was made on another GPU context.
    WrongDevice,
    /// An image file could not be read or decoded.
    Image(String),
    /// A file could not be read or written.
    Io(String),
    /// A .npy file with the wrong shape or dtype.
    Npy(String),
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
            Error::BadMatrix(msg)
            | Error::BadSampler(msg)
            | Error::BadTexture(msg)
            | Error::BadBounds(msg)
            | Error::BadProcedural(msg) => {
                f.write_str(msg)
            }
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
            Error::Gpu(msg) => write!(f, "GPU error: {msg}"),
            Error::WrongDevice => f.write_str(
                "the texture was uploaded by another GPU context: upload it with the one that samples",
            ),
            Error::Image(msg) => write!(f, "image: {msg}"),
            Error::Io(msg) => write!(f, "{msg}"),
            Error::Npy(msg) => write!(f, "{msg}"),
        }
    }
}

impl std::error::Error for Error {}

/// `WxH`, or `WxHxD` for a volume.
fn dims(width: u32, height: u32, depth: u32) -> String {
    if depth == 1 {
        format!("{width}x{height}")
    } else {
        format!("{width}x{height}x{depth}")
    }
}
