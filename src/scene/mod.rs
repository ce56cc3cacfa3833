//! Scenes rendered through the library: a TOML file names textures, objects with their
//! materials, a camera and an image size. [`Scene::render`] follows one path a pixel on the CPU
//! (in f64, through mirror reflections), carrying the pixel's footprint as ray differentials
//! (`footprint.rs`: Igehy 1999, as pbrt-v4's `RayDifferential`), gathers every material's
//! queries into one bulk lookup on a backend, shades, and returns the image.
//!
//! **Footprints, material by material** (the rules and their sources):
//! - 2D textures: uv derivatives from the hit point's differentials and the shape's analytic
//!   `dp/du`, `dp/dv` (least squares, pbrt-v4), through the material's matrix, looked up with
//!   [`crate::LookupMip2d`] by [`crate::GradQuery`]: trilinear, up to 16 anisotropic taps
//!   (the default), Vulkan's lod rule.
//! - Sphere maps: the uv of the eye-space normal (or of the reflected view, OpenGL's formula)
//!   differentiated through the normal's derivative (`dN = dN/dp dp`, analytic), then as 2D.
//! - Cube environments (the background, what mirrors reflect): the lod of the direction's
//!   spread on the face, `log2(n max(|d(s, t)/dx|, |d(s, t)/dy|))`, on the environment's box
//!   mip chain, trilinear and seamless.
//! - Rough reflections: the prefiltered environment at the larger of the roughness's lod
//!   (`roughness * (levels - 1)`) and the reflected footprint's.
//! - Stripes: the exact box integral of the square wave over the footprint's parallelogram
//!   (no texture, no lookup: `footprint::stripes_coverage`).
//! - Carved volumes: trilinear on the base level, no 3D level of detail (the shipped wood is
//!   magnified: 64^3 texels over objects about 200 pixels wide); minified volumes are the
//!   planner's business through supersampling.
//! - Mirrors: `R = D - 2 (D . N) N` with Igehy's differential of the reflection, curvature
//!   from the analytic normal's derivative (spheres, tori; planes and boxes are flat); paths
//!   follow up to 4 mirror bounces, then read the last mirror's environment.
//!
//! **The truth**: [`Scene::render_reference`] (k x k stratified sub-pixel rays, every lookup
//! through the f64 reference at full precision, box-filtered over the pixel). **Planning**:
//! [`Scene::plan_table`] measures every material's candidates (filtering, samples a pixel,
//! format, weight bits, stored level, backend) against it on the pixels chosen by (three in
//! four) and the held-out ones (every fourth); [`ScenePlanTable::choose`] takes the cheapest
//! within budget on both. A pixel belongs to the material its center path ends on; the
//! materials' pixels are disjoint, so each within budget keeps the whole image within it (max:
//! the largest; RMS: a weighted mean of squares).
//!
//! ```
//! use texsample::scene::Scene;
//! let scene = Scene::from_toml(r#"
//!     [camera]
//!     eye = [0.0, 0.0, -3.0]
//!     target = [0.0, 0.0, 0.0]
//!     fov_deg = 40.0
//!     width = 32
//!     height = 24
//!
//!     [textures.checks]
//!     kind = "checker"
//!     size = 64
//!     cells = 8
//!
//!     [[objects]]
//!     shape = "sphere"
//!     radius = 1.0
//!     material = { kind = "texture", texture = "checks" }
//! "#, std::path::Path::new("."))?;
//! let backend = texsample::AnyBackend::Cpu(texsample::Cpu::new());
//! let image = scene.render(&backend)?;
//! assert_eq!(image.pixels.len(), 32 * 24);
//! # Ok::<(), texsample::Error>(())
//! ```

mod bvh;
mod footprint;
mod mesh;
mod mesh_load;
#[cfg(test)]
mod mesh_tests;
mod planning;
mod reference;
mod render;
mod report;
mod shapes;
mod surface;
mod textures;

pub use mesh::Mesh;
pub use planning::{ScenePlanTable, SAMPLE_SIDES, TIMING_ROUNDS};
pub use reference::REFERENCE_K;
pub use report::{Image, MaterialPlan, PlannedRender, SceneCandidate};
pub use textures::bricks;

use crate::Error;
use crate::SceneProblem;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The pinhole camera.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Where the eye is.
    pub eye: [f64; 3],
    /// The point at the image's center.
    pub target: [f64; 3],
    /// Up (default +y).
    #[serde(default = "up")]
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

fn up() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// One directional light and an ambient term: albedo materials shade as
/// `albedo * (ambient + (1 - ambient) max(0, n . l))`; reflections are not lit.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    /// Towards the light (normalized when used).
    #[serde(default = "light_dir")]
    pub direction: [f64; 3],
    /// 0 to 1.
    #[serde(default = "ambient")]
    pub ambient: f64,
}

fn light_dir() -> [f64; 3] {
    [0.4, 1.0, -0.3]
}

fn ambient() -> f64 {
    0.3
}

impl Default for Light {
    fn default() -> Self {
        Light {
            direction: light_dir(),
            ambient: ambient(),
        }
    }
}

/// A texture a scene names: a file, or one made procedurally.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum TextureDesc {
    /// A 2D image file (png, jpg, hdr, exr), relative to the scene file.
    File {
        /// The path.
        path: PathBuf,
        /// How an 8-bit image is read: `auto` (the default: color images sRGB, gray linear),
        /// `srgb` or `linear` ([`crate::ColorSpace`]).
        #[serde(default)]
        color: crate::ColorSpace,
    },
    /// The lecture's tileable brick wall, `size x size` rgba8.
    Bricks {
        /// Side in texels.
        size: u32,
    },
    /// A checkerboard of `cells x cells` squares, `size x size` rgba8.
    Checker {
        /// Side in texels.
        size: u32,
        /// Squares across.
        cells: u32,
    },
    /// Checks, fine stripes and noise mixed, `size x size` rgba8: every frequency at once (the
    /// grazing-plane scene's).
    Pattern {
        /// Side in texels.
        size: u32,
    },
    /// A 3D wood texture (rings around the z axis with noise), `size^3` rgba32float.
    Wood {
        /// Side in texels.
        size: u32,
    },
    /// A cube-map room (tiled walls, a bright window, floor and ceiling), faces `size^2`
    /// rgba32float.
    Room {
        /// Face side in texels.
        size: u32,
    },
    /// A latitude-longitude (equirectangular) panorama file (png, jpg, hdr, exr; row 0 is +y),
    /// resampled into a cube map of `size^2` rgba32float faces
    /// ([`TextureCube::from_latlong`](crate::TextureCube::from_latlong)), for backgrounds,
    /// mirrors and rough reflections.
    Latlong {
        /// The path, relative to the scene file.
        path: PathBuf,
        /// The cube's face side in texels.
        size: u32,
        /// How an 8-bit panorama is read (as `file`'s `color`).
        #[serde(default)]
        color: crate::ColorSpace,
    },
    /// A sphere map of a lit ball (key and rim light), `size^2` rgba32float.
    Studio {
        /// Side in texels.
        size: u32,
    },
}

/// How an object's surface is colored.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Material {
    /// A 2D texture through the shape's uv mapping and a texture matrix
    /// `uv' = R(rotate) (uv * repeat) + offset`.
    Texture {
        /// The texture's name.
        texture: String,
        /// Repeats across u and v (default 1, 1).
        #[serde(default = "ones")]
        repeat: [f32; 2],
        /// Added after the repeat.
        #[serde(default)]
        offset: [f32; 2],
        /// Rotation of the texture, degrees.
        #[serde(default)]
        rotate_deg: f32,
        /// Wrap mode (default repeat).
        #[serde(default = "repeat_wrap")]
        wrap: String,
        /// Wrap mode along v, where it differs from `wrap` (unset: `wrap`).
        #[serde(default)]
        wrap_v: Option<String>,
        /// The filtering of the default render (unset: anisotropic up to 16): `nearest` or
        /// `linear` (the base level, no mips), `trilinear`, `aniso` (trilinear with up to
        /// `max_aniso` taps). A budget's plan chooses for itself.
        #[serde(default)]
        filter: Option<FilterChoice>,
        /// Anisotropic taps at most with `filter = "aniso"` (1 to 16; default 16).
        #[serde(default = "sixteen")]
        max_aniso: u32,
    },
    /// A mesh's own material: its file's base color texture with its sampler's wrap modes and
    /// filter and its texture transform (glTF `baseColorTexture`, `KHR_texture_transform`; an
    /// OBJ's MTL `map_Kd`), read as a `texture` material. Only on `shape = "mesh"`.
    Mesh,
    /// A 3D texture carved: the object-space point mapped into [0, 1]^3 by the shape's box.
    Volume {
        /// The 3D texture's name.
        texture: String,
    },
    /// The procedural stripes at the object-space point (exact, no texture memory).
    Stripes {
        /// Angular frequency.
        omega: f32,
        /// x, y or z.
        #[serde(default = "axis_x")]
        axis: String,
    },
    /// A mirror reflecting a cube environment.
    Mirror {
        /// The cube texture's name.
        environment: String,
    },
    /// A rough reflection: the prefiltered cube environment at this roughness (0 to 1).
    Rough {
        /// The cube texture's name.
        environment: String,
        /// 0 (mirror) to 1.
        roughness: f32,
    },
    /// A sphere-mapped object: the sphere map looked up by the eye-space normal (the
    /// lecture's lit-sphere material), or with `reflect` a mirror of the sphere-map
    /// environment (OpenGL's sphere map of the eye-space view reflected about the normal).
    Spheremap {
        /// The sphere map's name.
        texture: String,
        /// Mirror the environment instead of reading the lit sphere by normal.
        #[serde(default)]
        reflect: bool,
    },
}

/// A texture material's own filtering (`filter = "..."`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterChoice {
    /// Nearest texel of the base level.
    Nearest,
    /// Bilinear on the base level (point sampling of the footprint's center).
    Linear,
    /// Trilinear by the footprint (isotropic).
    Trilinear,
    /// Trilinear with up to `max_aniso` taps along the footprint's long axis.
    Aniso,
}

fn sixteen() -> u32 {
    16
}

fn ones() -> [f32; 2] {
    [1.0, 1.0]
}

fn repeat_wrap() -> String {
    "repeat".into()
}

fn axis_x() -> String {
    "x".into()
}

/// An analytic shape in object space.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase")]
pub enum Shape {
    /// A sphere at the origin; uv: longitude, latitude.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A torus around the y axis; uv: around the ring, around the tube.
    Torus {
        /// Distance of the tube's center from the axis.
        major: f64,
        /// Tube radius.
        minor: f64,
    },
    /// A square in the y = 0 plane, `size[0]` along x, `size[1]` along z; uv across it.
    Plane {
        /// Extent along x and z.
        size: [f64; 2],
    },
    /// A box centered at the origin; uv across each face.
    Box {
        /// Extent along x, y, z.
        size: [f64; 3],
    },
    /// A triangle mesh from a file (`.obj`, `.gltf`, `.glb`, relative to the scene file), with
    /// its own uv; see [`Mesh`] and `docs/scenes.md` for what is read.
    Mesh {
        /// The file.
        path: PathBuf,
    },
}

/// A shape placed in the world with a material.
#[derive(Clone, Debug, Deserialize)]
pub struct Object {
    /// The shape.
    #[serde(flatten)]
    pub shape: Shape,
    /// World position of the object's origin.
    #[serde(default)]
    pub translate: [f64; 3],
    /// Rotation about x, then y, then z, degrees.
    #[serde(default)]
    pub rotate_deg: [f64; 3],
    /// Uniform scale.
    #[serde(default = "one")]
    pub scale: f64,
    /// Its material.
    pub material: Material,
}

fn one() -> f64 {
    1.0
}

/// What rays that hit nothing see: a color, or a cube environment.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Background {
    /// Linear RGB.
    Color([f32; 3]),
    /// A cube texture's name.
    Environment {
        /// The cube texture's name.
        environment: String,
    },
}

impl Default for Background {
    fn default() -> Self {
        Background::Color([0.05, 0.05, 0.07])
    }
}

/// A scene file's contents.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Background (default a dark gray).
    #[serde(default)]
    pub background: Background,
    /// The camera and image size.
    pub camera: Camera,
    /// The light.
    #[serde(default)]
    pub light: Light,
    /// Textures by name.
    #[serde(default)]
    pub textures: BTreeMap<String, TextureDesc>,
    /// The objects.
    pub objects: Vec<Object>,
}

/// A scene ready to render: the file's description with its textures made.
pub struct Scene {
    /// The description.
    pub file: SceneFile,
    textures: textures::Textures,
    /// Prefiltered environments (rgba32float), made on first use by a rough material.
    prefiltered: std::sync::Mutex<BTreeMap<String, crate::MipChainCube>>,
    /// Environments' box mip chains by format, made on first use.
    chains: std::sync::Mutex<BTreeMap<(String, &'static str), crate::MipChainCube>>,
    /// 2D textures as stored by a variant (format, level) with their mip chains.
    #[allow(clippy::type_complexity)]
    stored: std::sync::Mutex<
        BTreeMap<(String, &'static str, u32), (crate::Texture2d, crate::MipChain2d)>,
    >,
    /// Reference images by k, made on first use.
    references: std::sync::Mutex<BTreeMap<u32, Image>>,
    /// Each object's mesh (none for the analytic shapes).
    meshes: Vec<Option<std::sync::Arc<Mesh>>>,
}

impl Scene {
    /// Reads a scene file (paths inside relative to its folder).
    pub fn load(path: &Path) -> Result<Scene, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(format!("cannot read the scene {}", path.display()), e))?;
        Scene::from_toml(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// A scene from TOML text, texture paths relative to `dir`.
    pub fn from_toml(text: &str, dir: &Path) -> Result<Scene, Error> {
        let file: SceneFile = toml::from_str(text).map_err(|e| {
            let at = e.span().map_or(String::new(), |r| {
                let before = &text[..r.start.min(text.len())];
                let line = before.lines().count().max(1);
                let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                format!("line {line}, column {col}: ")
            });
            Error::BadScene(SceneProblem::File {
                message: format!("{at}{}", e.message().trim()),
            })
        })?;
        let c = &file.camera;
        if c.width == 0 || c.height == 0 || c.width > 8192 || c.height > 8192 {
            return Err(Error::BadScene(SceneProblem::ImageSize {
                width: c.width,
                height: c.height,
            }));
        }
        if !(c.fov_deg > 0.0 && c.fov_deg < 180.0) {
            return Err(Error::BadScene(SceneProblem::FieldOfView {
                got: c.fov_deg,
            }));
        }
        let mut file = file;
        let (meshes, own) = load_meshes(&mut file, dir)?;
        let textures = textures::Textures::make(&file, dir, own)?;
        Ok(Scene {
            file,
            meshes,
            textures,
            prefiltered: Default::default(),
            chains: Default::default(),
            stored: Default::default(),
            references: Default::default(),
        })
    }
}

impl Scene {
    /// Every object's placement (and mesh).
    fn placed(&self) -> Vec<shapes::Placed> {
        let objects = self.file.objects.iter().zip(&self.meshes);
        objects
            .map(|(o, m)| shapes::Placed::new(o, m.clone()))
            .collect()
    }
}

/// Reads every mesh object's file, and turns each `material = { kind = "mesh" }` into the
/// `texture` material its file describes, that texture named `mesh:<object index>` among the
/// scene's 2D textures (returned, for [`textures::Textures::make`]).
#[allow(clippy::type_complexity)]
fn load_meshes(
    file: &mut SceneFile,
    dir: &Path,
) -> Result<
    (
        Vec<Option<std::sync::Arc<Mesh>>>,
        BTreeMap<String, crate::Texture2d>,
    ),
    Error,
> {
    let mut meshes = Vec::new();
    let mut own = BTreeMap::new();
    for (i, o) in file.objects.iter_mut().enumerate() {
        let Shape::Mesh { path } = &o.shape else {
            if matches!(o.material, Material::Mesh) {
                return Err(Error::BadScene(SceneProblem::File {
                    message: format!(
                        "object {i} is not a mesh: material kind \"mesh\" reads a mesh file's \
                         own texture; give it another material"
                    ),
                }));
            }
            meshes.push(None);
            continue;
        };
        let full = dir.join(path);
        let loaded = mesh_load::load(&full)?;
        if matches!(o.material, Material::Mesh) {
            let Some(m) = loaded.material else {
                return Err(Error::BadScene(SceneProblem::Mesh {
                    path: full.display().to_string(),
                    message: "it names no base color texture; give the object a material \
                              such as { kind = \"texture\", texture = \"...\" }"
                        .into(),
                }));
            };
            let name = format!("mesh:{i}");
            o.material = Material::Texture {
                texture: name.clone(),
                repeat: m.repeat,
                offset: m.offset,
                rotate_deg: m.rotate_deg,
                wrap: m.wrap[0].name().into(),
                wrap_v: Some(m.wrap[1].name().into()),
                filter: m.filter,
                max_aniso: 16,
            };
            own.insert(name, m.texture);
        }
        meshes.push(Some(std::sync::Arc::new(loaded.mesh)));
    }
    Ok((meshes, own))
}
