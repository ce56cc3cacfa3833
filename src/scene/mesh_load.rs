//! Reading meshes: Wavefront OBJ (with its MTL's `map_Kd`) through `tobj`, glTF 2.0 (`.gltf`
//! with buffers and images embedded as data URIs or beside it, `.glb`) through `gltf`.
//!
//! - OBJ: polygons triangulated as fans, one vertex per distinct `v/vt/vn` corner (split
//!   vertices stay split), every object of the file in one mesh; `vt`'s v counts up from the
//!   image's bottom (OpenGL's convention), so v is flipped to our top-down v (`1 - vt`).
//! - glTF: the default scene's nodes (or, with none, every mesh) with their world transforms
//!   (normals by the inverse transpose), triangle primitives (`TRIANGLES`; other modes refused),
//!   `TEXCOORD_n` as the base color texture asks; uv as stored (glTF's origin is the image's top
//!   left, as ours). Its material: `baseColorTexture` (an 8-bit image, sRGB-encoded as the
//!   specification says: rgba8unorm-srgb), the sampler's `wrapS`/`wrapT` (REPEAT, MIRRORED_REPEAT,
//!   CLAMP_TO_EDGE), the minification filter (NEAREST, LINEAR: the base level; any MIPMAP one:
//!   trilinear; none given: our anisotropic default), `KHR_texture_transform` as the texture
//!   matrix. The base color factor, and every other texture of the material, are not used.
//! - Either: a mesh without texture coordinates is an error naming the file; missing normals
//!   shade flat; triangles with NaN or infinite corners and zero-area ones are dropped (counted).

use super::mesh::Mesh;
use super::FilterChoice;
use crate::{Error, SceneProblem, Texture2d, Wrap};
use glam::{DMat3, DMat4, DVec2, DVec3};
use std::path::Path;

/// The texture a mesh file's material names, with how to sample it.
pub(super) struct FileMaterial {
    pub texture: Texture2d,
    pub wrap: [Wrap; 2],
    pub filter: Option<FilterChoice>,
    /// The texture matrix's parts (`texture_matrix`'s): scale, offset, rotation in degrees.
    pub repeat: [f32; 2],
    pub offset: [f32; 2],
    pub rotate_deg: f32,
}

/// A mesh and its file's material, if it has a textured one.
pub(super) struct Loaded {
    pub mesh: Mesh,
    pub material: Option<FileMaterial>,
}

fn problem(path: &Path, message: impl Into<String>) -> Error {
    Error::BadScene(SceneProblem::Mesh {
        path: path.display().to_string(),
        message: message.into(),
    })
}

impl Mesh {
    /// Reads a mesh file (`.obj`, `.gltf`, `.glb`; `docs/scenes.md` says what is read), without
    /// its material.
    pub fn load(path: impl AsRef<Path>) -> Result<Mesh, Error> {
        load(path.as_ref()).map(|l| l.mesh)
    }
}

/// Reads a mesh by its extension (`.obj`, `.gltf`, `.glb`).
pub(super) fn load(path: &Path) -> Result<Loaded, Error> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("obj") => load_obj(path),
        Some("gltf" | "glb") => load_gltf(path),
        _ => Err(problem(
            path,
            "give a Wavefront .obj or a glTF .gltf or .glb file",
        )),
    }
}

/// Accumulates vertices and triangles from several parts.
#[derive(Default)]
struct Parts {
    positions: Vec<DVec3>,
    uvs: Vec<DVec2>,
    normals: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    any_normals: bool,
}

impl Parts {
    fn finish(self, path: &Path, material: Option<FileMaterial>) -> Result<Loaded, Error> {
        let normals = self.any_normals.then_some(self.normals);
        let mesh = Mesh::new(
            path.to_path_buf(),
            self.positions,
            self.uvs,
            normals,
            self.tris,
        )
        .map_err(|m| problem(path, m))?;
        Ok(Loaded { mesh, material })
    }
}

fn load_obj(path: &Path) -> Result<Loaded, Error> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) =
        tobj::load_obj(path, &opts).map_err(|e| problem(path, format!("cannot read it: {e}")))?;
    let mut p = Parts::default();
    let mut textures = std::collections::BTreeSet::new();
    for m in &models {
        let mesh = &m.mesh;
        let n = mesh.positions.len() / 3;
        if mesh.texcoords.len() != 2 * n {
            return Err(problem(
                path,
                format!(
                    "its object '{}' has no texture coordinates (vt) on every vertex; \
                     give each face corner a v/vt index",
                    m.name
                ),
            ));
        }
        let base = p.positions.len() as u32;
        for i in 0..n {
            let f = |a: &[f32], k: usize, j: usize| a[k * i + j] as f64;
            p.positions.push(DVec3::new(
                f(&mesh.positions, 3, 0),
                f(&mesh.positions, 3, 1),
                f(&mesh.positions, 3, 2),
            ));
            p.uvs.push(DVec2::new(
                f(&mesh.texcoords, 2, 0),
                1.0 - f(&mesh.texcoords, 2, 1),
            ));
            p.normals.push(if mesh.normals.len() == 3 * n {
                DVec3::new(
                    f(&mesh.normals, 3, 0),
                    f(&mesh.normals, 3, 1),
                    f(&mesh.normals, 3, 2),
                )
            } else {
                DVec3::ZERO
            });
        }
        p.any_normals |= mesh.normals.len() == 3 * n;
        p.tris.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
        if let (Some(id), Ok(mats)) = (mesh.material_id, &materials) {
            if let Some(tex) = mats.get(id).and_then(|m| m.diffuse_texture.clone()) {
                textures.insert(tex);
            }
        }
    }
    let material = match textures.len() {
        0 => None,
        1 => {
            let name = textures.first().expect("one");
            let dir = path.parent().unwrap_or(Path::new("."));
            Some(FileMaterial {
                texture: Texture2d::open(dir.join(name))?,
                wrap: [Wrap::Repeat; 2],
                filter: None,
                repeat: [1.0, 1.0],
                offset: [0.0, 0.0],
                rotate_deg: 0.0,
            })
        }
        _ => return Err(several(path, textures.len())),
    };
    p.finish(path, material)
}

fn several(path: &Path, n: usize) -> Error {
    problem(
        path,
        format!(
            "its triangles use {n} different textures; one texture a mesh for now: split \
             the mesh into one file a texture, or give the object a material of its own"
        ),
    )
}

fn load_gltf(path: &Path) -> Result<Loaded, Error> {
    let (doc, buffers, images) =
        gltf::import(path).map_err(|e| problem(path, format!("cannot read it: {e}")))?;
    let mut prims: Vec<(gltf::Primitive<'_>, DMat4)> = Vec::new();
    fn walk<'a>(n: gltf::Node<'a>, parent: DMat4, out: &mut Vec<(gltf::Primitive<'a>, DMat4)>) {
        let m =
            parent * DMat4::from_cols_array_2d(&n.transform().matrix().map(|c| c.map(f64::from)));
        if let Some(mesh) = n.mesh() {
            out.extend(mesh.primitives().map(|p| (p, m)));
        }
        for c in n.children() {
            walk(c, m, out);
        }
    }
    match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene
            .nodes()
            .for_each(|n| walk(n, DMat4::IDENTITY, &mut prims)),
        None => doc
            .meshes()
            .for_each(|m| prims.extend(m.primitives().map(|p| (p, DMat4::IDENTITY)))),
    }
    let mut p = Parts::default();
    let mut infos = Vec::new();
    for (prim, m) in &prims {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err(problem(
                path,
                format!("a primitive draws {:?}; give TRIANGLES", prim.mode()),
            ));
        }
        let info = prim
            .material()
            .pbr_metallic_roughness()
            .base_color_texture();
        let set = info.as_ref().map_or(0, |i| {
            i.texture_transform()
                .and_then(|t| t.tex_coord())
                .unwrap_or(i.tex_coord())
        });
        let reader = prim.reader(|b| Some(&buffers[b.index()].0[..]));
        let pos: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or_else(|| problem(path, "a primitive has no POSITION"))?
            .collect();
        let uv: Vec<[f32; 2]> = match reader.read_tex_coords(set) {
            Some(t) => t.into_f32().collect(),
            None => {
                return Err(problem(
                    path,
                    format!(
                        "a primitive has no texture coordinates (TEXCOORD_{set}); export the \
                         mesh with uv"
                    ),
                ))
            }
        };
        let nrm: Option<Vec<[f32; 3]>> = reader.read_normals().map(|n| n.collect());
        let idx: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..pos.len() as u32).collect(),
        };
        let nm = DMat3::from_mat4(*m).inverse().transpose();
        let base = p.positions.len() as u32;
        for (i, q) in pos.iter().enumerate() {
            p.positions
                .push(m.transform_point3(DVec3::from_array(q.map(f64::from))));
            p.uvs.push(DVec2::from_array(
                uv.get(i).copied().unwrap_or([f32::NAN; 2]).map(f64::from),
            ));
            p.normals.push(
                nrm.as_ref()
                    .and_then(|n| n.get(i))
                    .map_or(DVec3::ZERO, |n| nm * DVec3::from_array(n.map(f64::from))),
            );
        }
        p.any_normals |= nrm.is_some();
        p.tris.extend(
            idx.chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
        if let Some(i) = info {
            infos.push(i);
        }
    }
    let mut sources: Vec<usize> = infos.iter().map(|i| i.texture().source().index()).collect();
    sources.sort_unstable();
    sources.dedup();
    let material = match sources.len() {
        0 => None,
        1 => Some(gltf_material(path, &infos[0], &images)?),
        n => return Err(several(path, n)),
    };
    p.finish(path, material)
}

fn gltf_material(
    path: &Path,
    info: &gltf::texture::Info<'_>,
    images: &[gltf::image::Data],
) -> Result<FileMaterial, Error> {
    use gltf::image::Format as F;
    use gltf::texture::{MinFilter, WrappingMode};
    let tex = info.texture();
    let img = &images[tex.source().index()];
    let (w, h) = (img.width, img.height);
    let px = &img.pixels;
    let texels = (w * h) as usize;
    let texture = match img.format {
        F::R8 | F::R8G8 | F::R8G8B8 | F::R8G8B8A8 => {
            let c = match img.format {
                F::R8 => 1,
                F::R8G8 => 2,
                F::R8G8B8 => 3,
                _ => 4,
            };
            let rgba: Vec<u8> = (0..texels)
                .flat_map(|i| {
                    let t = &px[i * c..i * c + c];
                    match c {
                        1 => [t[0], t[0], t[0], 255],
                        2 => [t[0], t[1], 0, 255],
                        3 => [t[0], t[1], t[2], 255],
                        _ => [t[0], t[1], t[2], t[3]],
                    }
                })
                .collect();
            // glTF's base color is sRGB-encoded (the specification's rule for it).
            Texture2d::from_srgba8(w, h, &rgba)?
        }
        other => {
            return Err(problem(
                path,
                format!("its base color image is {other:?}; give an 8-bit PNG or JPEG"),
            ))
        }
    };
    let wrap = |m: WrappingMode| match m {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::Mirror,
        WrappingMode::ClampToEdge => Wrap::Clamp,
    };
    let s = tex.sampler();
    let filter = s.min_filter().map(|f| match f {
        MinFilter::Nearest => FilterChoice::Nearest,
        MinFilter::Linear => FilterChoice::Linear,
        _ => FilterChoice::Trilinear,
    });
    let (mut repeat, mut offset, mut rotate_deg) = ([1.0, 1.0], [0.0, 0.0], 0.0);
    if let Some(t) = info.texture_transform() {
        // The extension's example (offset [0, 1], rotation pi/2, scale 1/2 reads the lower
        // left quadrant) fixes its rotation as clockwise in (u, v): ours counts the other way.
        (repeat, offset, rotate_deg) = (t.scale(), t.offset(), -t.rotation().to_degrees());
    }
    Ok(FileMaterial {
        texture,
        wrap: [wrap(s.wrap_s()), wrap(s.wrap_t())],
        filter,
        repeat,
        offset,
        rotate_deg,
    })
}
