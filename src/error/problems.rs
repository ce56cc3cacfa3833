//! What exactly is wrong inside each `Error::Bad*` category: typed values with the numbers a
//! caller can act on (the bits given, the axis and the corners, the face and its size), each
//! with the one-line message that says what to change.

use crate::{Filter, Format};
use std::fmt;

/// A texture matrix that cannot be applied ([`Error::BadMatrix`](crate::Error::BadMatrix)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MatrixProblem {
    /// An entry is NaN or infinite.
    NotFinite {
        /// 2 for a 2D texture matrix (3x3), 3 for a 3D one (4x4).
        dims: u32,
    },
    /// The bottom row is not (0, .., 0, 1).
    NotAffine {
        /// 2 or 3, as above.
        dims: u32,
        /// The bottom row given.
        bottom_row: Vec<f32>,
    },
}

/// A sampler setting out of range ([`Error::BadSampler`](crate::Error::BadSampler)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SamplerProblem {
    /// `weight_bits` outside 1 to 24.
    WeightBits {
        /// The bits given.
        got: u32,
    },
    /// `max_aniso` outside 1 to 16.
    MaxAniso {
        /// The value given.
        got: u32,
    },
    /// A NaN or infinite `lod_bias`.
    LodBias {
        /// The value given.
        got: f32,
    },
    /// `min_lod > max_lod`, or either NaN.
    LodRange {
        /// `min_lod` given.
        min: f32,
        /// `max_lod` given.
        max: f32,
    },
    /// A negative, NaN or infinite `cone_scale`.
    ConeScale {
        /// The value given.
        got: f32,
    },
    /// A cubic filter for a lookup that has nearest and linear only.
    CubicFilter {
        /// The lookup, in words ("cube lookups", "mip-mapped lookups", ...).
        lookup: &'static str,
        /// The filter given.
        filter: Filter,
    },
    /// A texture matrix on a 1D lookup.
    Matrix1d,
    /// A viewport whose width or height is not finite and positive.
    Viewport {
        /// The width given, pixels.
        width: f32,
        /// The height given, pixels.
        height: f32,
    },
}

/// Textures that do not fit together ([`Error::BadTexture`](crate::Error::BadTexture)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TextureProblem {
    /// sRGB storage asked of an image that is not 8-bit.
    SrgbNotEightBit {
        /// The image (its file, or its layout).
        image: String,
    },
    /// A cube face that is not square.
    FaceNotSquare {
        /// The face's index (+X, -X, +Y, -Y, +Z, -Z).
        face: usize,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// A cube face of another size or format than face 0.
    FacesDiffer {
        /// The face's index.
        face: usize,
        /// Its side.
        side: u32,
        /// Its format.
        format: Format,
        /// Face 0's side.
        first_side: u32,
        /// Face 0's format.
        first_format: Format,
    },
    /// An image that is not a horizontal cross (4S x 3S texels).
    CrossSize {
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// A 3D texture's slice of another size or format than slice 0.
    SlicesDiffer {
        /// The slice's index.
        slice: usize,
        /// Its width and height.
        size: [u32; 2],
        /// Its format.
        format: Format,
        /// Slice 0's width and height.
        first_size: [u32; 2],
        /// Slice 0's format.
        first_format: Format,
    },
    /// A procedural bake of more texels than texsample bakes at once.
    BakeTooLarge {
        /// The size asked for.
        size: [u32; 3],
        /// The most texels one bake makes.
        max_texels: u64,
    },
}

/// An upstream gradient that cannot be differentiated through
/// ([`Error::BadGradient`](crate::Error::BadGradient)).
#[derive(Debug, Clone, PartialEq)]
pub struct GradientProblem {
    /// The first non-finite value's index in the gradient slice.
    pub index: usize,
    /// Its query.
    pub query: usize,
    /// The value (NaN or infinite).
    pub value: f32,
}

/// A bounding box that cannot map positions into [0, 1]^3
/// ([`Error::BadBounds`](crate::Error::BadBounds)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BoundsProblem {
    /// A NaN or infinite corner.
    NotFinite {
        /// The box's min corner.
        min: [f32; 3],
        /// Its max corner.
        max: [f32; 3],
    },
    /// Max below min on an axis.
    Inverted {
        /// The axis: 0 x, 1 y, 2 z.
        axis: usize,
        /// The min corner's coordinate there.
        min: f32,
        /// The max corner's.
        max: f32,
    },
    /// An extent whose reciprocal is not a normal f32 (wider than about 8.5e37 or narrower
    /// than about 2.9e-39).
    Extent {
        /// The axis.
        axis: usize,
        /// `max - min` there, in f64.
        extent: f64,
    },
}

/// Procedural texture parameters out of range
/// ([`Error::BadProcedural`](crate::Error::BadProcedural)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ProceduralProblem {
    /// A frequency that is zero, subnormal, NaN or infinite.
    Frequency {
        /// The value given.
        got: f32,
    },
    /// A stripes direction that is zero or not finite.
    Direction {
        /// The direction given.
        got: [f32; 3],
    },
}

/// A plan that cannot be made or applied ([`Error::BadPlan`](crate::Error::BadPlan)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PlanProblem {
    /// An error budget that is NaN or negative.
    Budget {
        /// The budget given.
        got: f64,
    },
    /// Too few queries to choose by and to hold out.
    Queries {
        /// Queries to choose by.
        sample: usize,
        /// Queries held out.
        held_out: usize,
    },
    /// No backend to plan for.
    NoBackend,
    /// A plan applied to another texture than it was made for.
    Texture {
        /// The texture the plan is for, in words.
        plan: String,
        /// The texture given, in words.
        given: String,
    },
    /// A plan whose stored format has another channel count than the texture.
    Channels {
        /// The plan's storage format.
        format: Format,
        /// The texture's channels.
        given: usize,
    },
    /// A plan file that cannot be read (the JSON parser's message).
    File {
        /// What the parser said.
        message: String,
    },
}

/// A scene file that cannot be rendered ([`Error::BadScene`](crate::Error::BadScene)).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SceneProblem {
    /// The TOML does not parse or does not describe a scene (the parser's message, with the
    /// line and column).
    File {
        /// What the parser said.
        message: String,
    },
    /// An image size outside 1 to 8192 pixels a side.
    ImageSize {
        /// The width given.
        width: u32,
        /// The height given.
        height: u32,
    },
    /// A field of view outside (0, 180) degrees.
    FieldOfView {
        /// The degrees given.
        got: f64,
    },
    /// A generated texture's size outside 1 to its kind's largest.
    TextureSize {
        /// The texture's name in the file.
        name: String,
        /// The size given.
        size: u32,
        /// The largest its kind makes.
        max: u32,
    },
    /// A material names a texture the file does not define (of the kind it needs).
    UnknownTexture {
        /// The kind needed: "2D", "cube", "3D".
        kind: String,
        /// The name given.
        name: String,
    },
    /// A mesh file that cannot be read or used (no texture coordinates, no triangle left,
    /// a format other than OBJ or glTF, several textures on one mesh).
    Mesh {
        /// The file.
        path: String,
        /// What is wrong and what to change.
        message: String,
    },
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn row(r: &[f32]) -> String {
    let v: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", v.join(", "))
}

impl fmt::Display for MatrixProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let d = |dims: u32| if dims == 3 { "3D " } else { "" };
        match self {
            MatrixProblem::NotFinite { dims } => write!(
                f,
                "the {}texture matrix has a NaN or infinite entry; give finite entries",
                d(*dims)
            ),
            MatrixProblem::NotAffine { dims, bottom_row } => write!(
                f,
                "the {}texture matrix must be affine: its bottom row is {}, it must be {}",
                d(*dims),
                row(bottom_row),
                if *dims == 3 {
                    "(0, 0, 0, 1)"
                } else {
                    "(0, 0, 1)"
                }
            ),
        }
    }
}

impl fmt::Display for SamplerProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SamplerProblem::WeightBits { got } => write!(
                f,
                "weight_bits is {got}: give 1 to 24 (24 is full f32 precision, 8 what hardware keeps)"
            ),
            SamplerProblem::MaxAniso { got } => {
                write!(f, "max_aniso is {got}: give 1 (isotropic) to 16")
            }
            SamplerProblem::LodBias { got } => {
                write!(f, "lod_bias is {got}: give a finite number of levels")
            }
            SamplerProblem::LodRange { min, max } => write!(
                f,
                "the lod range is [{min}, {max}]: give min_lod <= max_lod, neither NaN"
            ),
            SamplerProblem::ConeScale { got } => write!(
                f,
                "cone_scale is {got}: give a finite, non-negative number of texture coordinates per unit"
            ),
            SamplerProblem::CubicFilter { lookup, filter } => write!(
                f,
                "{lookup} take nearest or linear filtering, not {}: the cubic filters are for 2D and 3D lookups",
                filter.name()
            ),
            SamplerProblem::Matrix1d => f.write_str(
                "1D lookups take no texture matrix: scale and offset the coordinates instead",
            ),
            SamplerProblem::Viewport { width, height } => write!(
                f,
                "viewport is {width}x{height}: give a finite, positive width and height in pixels"
            ),
        }
    }
}

impl fmt::Display for TextureProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TextureProblem::SrgbNotEightBit { image } => write!(
                f,
                "{image} is not an 8-bit image: sRGB storage (rgba8unorm-srgb) is for 8-bit \
                 images; read it as linear (decode sRGB-encoded floats before)"
            ),
            TextureProblem::FaceNotSquare {
                face,
                width,
                height,
            } => write!(
                f,
                "cube face {face} is {width}x{height}: cube faces must be square"
            ),
            TextureProblem::FacesDiffer {
                face,
                side,
                format,
                first_side,
                first_format,
            } => write!(
                f,
                "cube face {face} is {side}x{side} {}, face 0 is {first_side}x{first_side} {}: give six faces of one size and format",
                format.name(),
                first_format.name()
            ),
            TextureProblem::CrossSize { width, height } => write!(
                f,
                "a horizontal cross is 4 faces wide and 3 tall (4S x 3S texels); this image is {width}x{height}"
            ),
            TextureProblem::SlicesDiffer {
                slice,
                size,
                format,
                first_size,
                first_format,
            } => write!(
                f,
                "slice {slice} is {}x{} {}, slice 0 is {}x{} {}: give slices of one size and format",
                size[0],
                size[1],
                format.name(),
                first_size[0],
                first_size[1],
                first_format.name()
            ),
            TextureProblem::BakeTooLarge { size, max_texels } => write!(
                f,
                "a bake of {}x{}x{} = {} texels is more than texsample bakes at once \
                 ({max_texels}, 16 GiB of rgba32float): bake a smaller volume, or in slabs",
                size[0],
                size[1],
                size[2],
                size.iter().map(|&n| n as u64).product::<u64>()
            ),
        }
    }
}

impl fmt::Display for GradientProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "upstream gradient value {} (query {}) is {}: give finite gradients (clip or zero \
             them where the loss is undefined)",
            self.index, self.query, self.value
        )
    }
}

impl fmt::Display for BoundsProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BoundsProblem::NotFinite { min, max } => write!(
                f,
                "the bounding box {} .. {} has a NaN or infinite corner: give finite corners",
                row(min),
                row(max)
            ),
            BoundsProblem::Inverted { axis, min, max } => write!(
                f,
                "the bounding box's max is below its min on axis {} ({max} < {min}): swap them",
                AXES[*axis % 3]
            ),
            BoundsProblem::Extent { axis, extent } => write!(
                f,
                "the bounding box's extent on axis {} is {extent}: carving needs an extent whose \
                 reciprocal is a normal f32 (about 2.9e-39 to 8.5e37); rescale the model",
                AXES[*axis % 3]
            ),
        }
    }
}

impl fmt::Display for ProceduralProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProceduralProblem::Frequency { got } => write!(
                f,
                "frequency is {got}: give a finite, nonzero, normal f32 (omega for stripes, cells per unit otherwise)"
            ),
            ProceduralProblem::Direction { got } => write!(
                f,
                "the stripes' direction is {}: give a finite, nonzero vector",
                row(got)
            ),
        }
    }
}

impl fmt::Display for PlanProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanProblem::Budget { got } => {
                write!(f, "the error budget is {got}: give a number >= 0")
            }
            PlanProblem::Queries { sample, held_out } => write!(
                f,
                "{sample} sample and {held_out} held-out queries: give at least one of each \
                 (without a held-out set, at least 4 queries, every fourth is held out)"
            ),
            PlanProblem::NoBackend => f.write_str("no backend to plan for: give at least one"),
            PlanProblem::Texture { plan, given } => write!(
                f,
                "the plan is for a {plan} texture, this one is {given}: plan again for it"
            ),
            PlanProblem::Channels { format, given } => write!(
                f,
                "the plan stores {} ({} channels) but the texture has {given}: plan again for it",
                format.name(),
                format.channels()
            ),
            PlanProblem::File { message } => write!(f, "cannot read the plan: {message}"),
        }
    }
}

impl fmt::Display for SceneProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneProblem::File { message } => f.write_str(message),
            SceneProblem::ImageSize { width, height } => write!(
                f,
                "the image is {width}x{height}: give 1 to 8192 pixels a side"
            ),
            SceneProblem::FieldOfView { got } => {
                write!(f, "fov_deg is {got}: give 0 < fov < 180")
            }
            SceneProblem::TextureSize { name, size, max } => {
                write!(f, "texture '{name}' has size {size}: give 1 to {max}")
            }
            SceneProblem::UnknownTexture { kind, name } => write!(
                f,
                "no {kind} texture named '{name}': define it under [textures.{name}] with a kind \
                 that makes a {kind} texture"
            ),
            SceneProblem::Mesh { path, message } => write!(f, "the mesh {path}: {message}"),
        }
    }
}
