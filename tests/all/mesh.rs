//! Meshes in scenes (`src/scene/mesh.rs`, `mesh_load.rs`, `bvh.rs`): the BVH's hits equal
//! brute force on 10^5 random rays; OBJ and glTF files the tests write load as they say
//! (quads triangulated, shared and split vertices, missing uv, degenerate and NaN triangles);
//! a glTF's sampler and KHR_texture_transform read as the same material written by hand, and
//! the extension's own example reads the quadrant it names; a finely tessellated UV sphere
//! renders as the analytic sphere, on both backends. (The barycentric kernel's uv and its
//! derivatives against the ray's own and against central differences are unit tests in
//! `src/scene/mesh_tests.rs`.)

use crate::common;
use glam::{DVec3, Vec3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use texsample::scene::{Mesh, Scene};
use texsample::{AnyBackend, Cpu, Error, Gpu, SceneProblem};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("texsample-mesh-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A UV sphere of radius 1 with the analytic sphere's uv (u = atan2(z, x) / 2 pi + 1/2,
/// v = acos(y) / pi; `vt` = (u, 1 - v), OBJ's bottom-up v), `nu x nv` quads (the seam's
/// vertices split: u = 0 and u = 1 are distinct vertices), unit normals; the pole rows' quads
/// have two corners at the pole, so one of their two triangles has zero area.
pub fn uv_sphere_obj(nu: usize, nv: usize) -> String {
    let mut s = String::new();
    let tau = std::f64::consts::TAU;
    for j in 0..=nv {
        for i in 0..=nu {
            let (u, v) = (i as f64 / nu as f64, j as f64 / nv as f64);
            let (ph, th) = (tau * (u - 0.5), std::f64::consts::PI * v);
            let p = DVec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            writeln!(s, "v {} {} {}", p.x, p.y, p.z).unwrap();
            writeln!(s, "vt {u} {}", 1.0 - v).unwrap();
            writeln!(s, "vn {} {} {}", p.x, p.y, p.z).unwrap();
        }
    }
    let at = |i: usize, j: usize| j * (nu + 1) + i + 1;
    for j in 0..nv {
        for i in 0..nu {
            let c = [at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)];
            let f: Vec<String> = c.iter().map(|k| format!("{k}/{k}/{k}")).collect();
            writeln!(s, "f {}", f.join(" ")).unwrap();
        }
    }
    s
}

/// A smooth function on the sphere as a 256 x 128 lat-long PNG (continuous across the seam
/// and constant at the poles: every term in u is multiplied by sin(pi v)).
fn smooth_png(path: &Path) {
    let img = image::RgbImage::from_fn(256, 128, |x, y| {
        let (u, v) = ((x as f64 + 0.5) / 256.0, (y as f64 + 0.5) / 128.0);
        let s = (std::f64::consts::PI * v).sin();
        let tau = std::f64::consts::TAU;
        let c = [
            0.5 + 0.4 * s * (tau * u).sin(),
            0.5 + 0.4 * (std::f64::consts::PI * v).cos(),
            0.5 + 0.4 * s * (tau * u).cos(),
        ];
        image::Rgb(c.map(|c| (c * 255.0).round() as u8))
    });
    img.save(path).unwrap();
}

fn scene_with(dir: &Path, object: &str) -> Result<Scene, Error> {
    let text = format!(
        r#"
        background = [1.0, 0.0, 1.0]
        [camera]
        eye = [0.0, 0.3, -3.2]
        target = [0.0, 0.0, 0.0]
        fov_deg = 45.0
        width = 96
        height = 80
        [textures.smooth]
        kind = "file"
        path = "smooth.png"
        [[objects]]
        {object}
        "#
    );
    Scene::from_toml(&text, dir)
}

/// The same sphere, analytic and as a 512 x 256 UV-sphere mesh, with a smooth texture, lit:
/// on pixels whose 3 x 3 neighbourhood is all sphere in both renders (the silhouette differs
/// by the tessellation), the colors agree within 2e-3. Where that comes from: the mesh's
/// surface is within the sagitta `1 - cos(pi / 256)` = 7.5e-5 of the sphere, so hit points,
/// normals and uv move by about that (the texture's slope is at most 0.4 * 2 pi a unit of u:
/// 2e-4 in color), and the footprints differ (the triangle's flat dp/du against the sphere's
/// curved one) by a few percent, which moves the trilinear blend between two levels of a
/// smooth texture by about 1e-3. Mesh uv comes from the barycentric kernel; the GPU's render
/// of the mesh equals the CPU's bit for bit (lavapipe).
#[test]
fn mesh_sphere_renders_as_the_analytic_sphere() {
    let d = dir("sphere");
    smooth_png(&d.join("smooth.png"));
    std::fs::write(d.join("sphere.obj"), uv_sphere_obj(512, 256)).unwrap();
    let mat = r#"material = { kind = "texture", texture = "smooth" }"#;
    let analytic = scene_with(&d, &format!("shape = \"sphere\"\nradius = 1.0\n{mat}")).unwrap();
    let mesh = scene_with(
        &d,
        &format!("shape = \"mesh\"\npath = \"sphere.obj\"\n{mat}"),
    )
    .unwrap();
    let cpu = AnyBackend::Cpu(Cpu::new());
    let (a, m) = (analytic.render(&cpu).unwrap(), mesh.render(&cpu).unwrap());
    let bg = Vec3::new(1.0, 0.0, 1.0);
    let (w, h) = (a.width as i32, a.height as i32);
    let sphere = |img: &texsample::scene::Image, x: i32, y: i32| {
        x >= 0 && y >= 0 && x < w && y < h && img.pixels[(y * w + x) as usize] != bg
    };
    let (mut worst, mut sum, mut n) = (0.0f32, 0.0f64, 0usize);
    for y in 0..h {
        for x in 0..w {
            let inner = (-1..=1).all(|dy| {
                (-1..=1).all(|dx| sphere(&a, x + dx, y + dy) && sphere(&m, x + dx, y + dy))
            });
            if inner {
                let i = (y * w + x) as usize;
                let e = (a.pixels[i] - m.pixels[i]).abs().max_element();
                worst = worst.max(e);
                sum += e as f64;
                n += 1;
            }
        }
    }
    println!(
        "mesh sphere vs analytic: {n} inner pixels, max diff {worst:.2e}, mean {:.2e}",
        sum / n as f64
    );
    assert!(n > 2500, "{n} inner pixels");
    assert!(worst <= 2e-3, "{worst}");
    if common::gpu().is_some() {
        let g = mesh.render(&AnyBackend::Gpu(Gpu::new().unwrap())).unwrap();
        let (max, _) = g.error(&m);
        println!("mesh sphere: GPU vs CPU image max diff {max:e}");
        assert_eq!(max, 0.0);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The BVH's nearest hit equals testing every triangle, on 10^5 random rays against a soup of
/// 3,000 random triangles (overlapping, every size and slant) inside a 32 x 32 UV sphere, rays
/// from a box around it towards random points near its center (some start inside): the same
/// triangle, or where two share the hit point (an edge, a vertex), the same distance within
/// 1e-12 relative; about 70% hit (the points aimed at fill the box [-1.2, 1.2]^3, which the
/// sphere does not), and every miss agrees.
#[test]
fn bvh_hits_equal_brute_force() {
    let d = dir("bvh");
    let mut obj = uv_sphere_obj(32, 32);
    let mut rng = fastrand::Rng::with_seed(5);
    let first = (33 * 33) + 1;
    obj.push_str("o soup\n");
    for t in 0..3000 {
        let c = DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5) * 1.6;
        let size = 0.01 + 0.3 * rng.f64().powi(3);
        for _ in 0..3 {
            let p = c + DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5) * size;
            writeln!(obj, "v {} {} {}\nvt 0.5 0.5", p.x, p.y, p.z).unwrap();
        }
        let k = first + 3 * t;
        writeln!(obj, "f {k}/{k} {}/{} {}/{}", k + 1, k + 1, k + 2, k + 2).unwrap();
    }
    std::fs::write(d.join("soup.obj"), obj).unwrap();
    let mesh = Mesh::load(d.join("soup.obj")).unwrap();
    let (mut hits, mut ties) = (0, 0);
    for _ in 0..100_000 {
        let o = DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5) * 4.0;
        let target = DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5) * 2.4;
        let dir = (target - o).normalize();
        let (a, b) = (mesh.nearest(o, dir), mesh.nearest_brute_force(o, dir));
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                hits += 1;
                if a.1 != b.1 {
                    ties += 1;
                    assert!((a.0 - b.0).abs() <= 1e-12 * b.0, "{a:?} vs {b:?}");
                }
            }
            _ => panic!("BVH {a:?} vs brute force {b:?} from {o} along {dir}"),
        }
    }
    println!(
        "BVH vs brute force: {} triangles, 100000 rays, {hits} hits, {ties} on shared points",
        mesh.triangles()
    );
    assert!(hits > 50_000 && hits < 100_000, "{hits}");
    std::fs::remove_dir_all(&d).ok();
}

fn load_err(d: &Path, name: &str, text: &str) -> String {
    std::fs::write(d.join(name), text).unwrap();
    match Mesh::load(d.join(name)) {
        Err(e @ Error::BadScene(SceneProblem::Mesh { .. })) => e.to_string(),
        other => panic!("{name}: {other:?}"),
    }
}

/// OBJ files as users write them: a quad is two triangles; a cube with a uv of its own on every
/// face keeps its corners split (24 vertices, not 8); a triangle with a NaN corner and a
/// zero-area one are dropped and counted; a file without `vt`, one whose every triangle is
/// degenerate, a file that is not there and an unknown extension are clear errors naming the
/// file and what to give.
#[test]
fn obj_files_load_as_they_say() {
    let d = dir("obj");
    let quad =
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";
    std::fs::write(d.join("quad.obj"), quad).unwrap();
    let m = Mesh::load(d.join("quad.obj")).unwrap();
    assert_eq!((m.triangles(), m.dropped), (2, 0));
    // A unit cube: 8 positions, 4 uv corners, each face its own uv (24 distinct corners).
    let mut cube = String::new();
    for i in 0..8 {
        writeln!(cube, "v {} {} {}", i & 1, (i >> 1) & 1, (i >> 2) & 1).unwrap();
    }
    cube.push_str("vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n");
    for f in [
        [1, 2, 4, 3],
        [5, 7, 8, 6],
        [1, 5, 6, 2],
        [3, 4, 8, 7],
        [1, 3, 7, 5],
        [2, 6, 8, 4],
    ] {
        writeln!(cube, "f {}/1 {}/2 {}/3 {}/4", f[0], f[1], f[2], f[3]).unwrap();
    }
    std::fs::write(d.join("cube.obj"), &cube).unwrap();
    let c = Mesh::load(d.join("cube.obj")).unwrap();
    assert_eq!(c.triangles(), 12);
    // Split vertices: a ray into the +x face near a corner reads that face's uv (the BVH sees
    // the triangles; the uv of each corner is the face's), and the box has all 12.
    let hit = c.nearest(DVec3::new(3.0, 0.5, 0.5), DVec3::NEG_X).unwrap();
    assert!((hit.0 - 2.0).abs() < 1e-12, "{hit:?}");
    let bad = format!("{quad}v nan 0 0\nv 2 0 0\nv 3 0 0\nf 5/1 2/2 3/3\nf 2/1 6/2 7/3\n");
    std::fs::write(d.join("bad.obj"), bad).unwrap();
    let b = Mesh::load(d.join("bad.obj")).unwrap();
    println!(
        "bad.obj: {} triangles kept, {} dropped",
        b.triangles(),
        b.dropped
    );
    assert_eq!((b.triangles(), b.dropped), (2, 2));
    let e = load_err(&d, "nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    println!("{e}");
    assert!(
        e.contains("nouv.obj") && e.contains("texture coordinates"),
        "{e}"
    );
    let e = load_err(
        &d,
        "flat.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nvt 0 0\nf 1/1 2/1 3/1\n",
    );
    assert!(e.contains("flat.obj") && e.contains("nonzero area"), "{e}");
    let e = load_err(&d, "mesh.ply", "ply\n");
    assert!(e.contains(".obj") && e.contains(".gltf"), "{e}");
    let e = match Mesh::load(d.join("missing.obj")) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a missing file loaded"),
    };
    assert!(e.contains("missing.obj"), "{e}");
    // A scene that asks a sphere for its mesh material, or a mesh file for a texture it lacks.
    let scene = |o: &str| {
        let t = format!(
            "[camera]\neye = [0.0, 0.0, -3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_deg = 40.0\n\
             width = 8\nheight = 8\n[[objects]]\n{o}\nmaterial = {{ kind = \"mesh\" }}\n"
        );
        Scene::from_toml(&t, &d)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let e = scene("shape = \"sphere\"\nradius = 1.0");
    assert!(e.contains("not a mesh"), "{e}");
    let e = scene("shape = \"mesh\"\npath = \"quad.obj\"");
    assert!(
        e.contains("quad.obj") && e.contains("base color texture"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// The quad x, y in [-1, 1] at z = 0 facing the camera at -z: positions, uv (glTF's, v = 0 at
/// the top), indices, as one little-endian buffer; the OBJ twin flips v.
fn quad_buffer() -> (Vec<u8>, [usize; 3]) {
    let pos: [[f32; 3]; 4] = [[-1., -1., 0.], [1., -1., 0.], [1., 1., 0.], [-1., 1., 0.]];
    let uv: [[f32; 2]; 4] = [[0., 1.], [1., 1.], [1., 0.], [0., 0.]];
    let idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut b = Vec::new();
    pos.iter().flatten().for_each(|f| b.extend(f.to_le_bytes()));
    uv.iter().flatten().for_each(|f| b.extend(f.to_le_bytes()));
    idx.iter().for_each(|i| b.extend(i.to_le_bytes()));
    b.extend([0, 0]); // to 4 bytes
    (b, [48, 32, 12])
}

const QUAD_OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
                        f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

fn base64(data: &[u8]) -> String {
    let t = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(t[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// How the glTF holds its buffer and image.
#[derive(Clone, Copy, Debug)]
enum Holding {
    /// A .glb: the buffer is the binary chunk, the image a buffer view in it.
    Glb,
    /// A .gltf with both as base64 data URIs.
    DataUri,
    /// A .gltf with quad.bin and the PNG beside it.
    Beside,
}

/// Writes the quad as glTF (`sampler`, `transform`: JSON objects) textured by `png`.
fn write_gltf(
    d: &Path,
    name: &str,
    how: Holding,
    png: &[u8],
    sampler: &str,
    transform: &str,
) -> PathBuf {
    let (mut buf, [p, t, i]) = quad_buffer();
    let image_view = buf.len();
    if matches!(how, Holding::Glb) {
        buf.extend(png);
        while buf.len() % 4 != 0 {
            buf.push(0);
        }
    }
    let (buffer, image) = match how {
        Holding::Glb => (
            format!(r#"{{"byteLength": {}}}"#, buf.len()),
            r#"{"bufferView": 3, "mimeType": "image/png"}"#.to_string(),
        ),
        Holding::DataUri => (
            format!(
                r#"{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}"#,
                buf.len(),
                base64(&buf)
            ),
            format!(r#"{{"uri": "data:image/png;base64,{}"}}"#, base64(png)),
        ),
        Holding::Beside => {
            std::fs::write(d.join(format!("{name}.bin")), &buf).unwrap();
            std::fs::write(d.join(format!("{name}.png")), png).unwrap();
            (
                format!(r#"{{"byteLength": {}, "uri": "{name}.bin"}}"#, buf.len()),
                format!(r#"{{"uri": "{name}.png"}}"#),
            )
        }
    };
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_texture_transform"],
        "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}},
            "indices": 2, "material": 0}}]}}],
        "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0,
            "extensions": {{"KHR_texture_transform": {transform}}}}}}}}}],
        "textures": [{{"source": 0, "sampler": 0}}], "samplers": [{sampler}],
        "images": [{image}], "buffers": [{buffer}],
        "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {p}}},
            {{"buffer": 0, "byteOffset": {p}, "byteLength": {t}}},
            {{"buffer": 0, "byteOffset": {}, "byteLength": {i}}},
            {{"buffer": 0, "byteOffset": {image_view}, "byteLength": {}}}],
        "accessors": [
            {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [-1, -1, 0], "max": [1, 1, 0]}},
            {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
            {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#,
        p + t,
        png.len()
    );
    let json = if matches!(how, Holding::Glb) {
        json
    } else {
        // Only the GLB has the image's buffer view.
        json.replace(&format!(",\n            {{\"buffer\": 0, \"byteOffset\": {image_view}, \"byteLength\": {}}}", png.len()), "")
    };
    let path = d.join(match how {
        Holding::Glb => format!("{name}.glb"),
        _ => format!("{name}.gltf"),
    });
    if let Holding::Glb = how {
        let mut j = json.into_bytes();
        while j.len() % 4 != 0 {
            j.push(b' ');
        }
        let mut glb = Vec::new();
        glb.extend(b"glTF");
        glb.extend(2u32.to_le_bytes());
        glb.extend(((12 + 8 + j.len() + 8 + buf.len()) as u32).to_le_bytes());
        glb.extend((j.len() as u32).to_le_bytes());
        glb.extend(0x4E4F534Au32.to_le_bytes());
        glb.extend(&j);
        glb.extend((buf.len() as u32).to_le_bytes());
        glb.extend(0x004E4942u32.to_le_bytes());
        glb.extend(&buf);
        std::fs::write(&path, glb).unwrap();
    } else {
        std::fs::write(&path, json).unwrap();
    }
    path
}

fn png_bytes(img: &image::RgbaImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

fn quad_scene(d: &Path, object: &str) -> Scene {
    let text = format!(
        "background = [1.0, 0.0, 1.0]\n[camera]\neye = [0.0, 0.0, -2.5]\ntarget = [0.0, 0.0, 0.0]\n\
         fov_deg = 60.0\nwidth = 40\nheight = 40\n[light]\nambient = 1.0\n\
         [textures.t]\nkind = \"file\"\npath = \"t.png\"\n[[objects]]\n{object}\n"
    );
    Scene::from_toml(&text, d).unwrap()
}

/// A glTF quad with `material = { kind = "mesh" }` (its base color texture, a sampler of
/// CLAMP_TO_EDGE in s and MIRRORED_REPEAT in t, minification NEAREST, a KHR_texture_transform of
/// offset, rotation and scale) renders bit for bit as its OBJ twin with the same texture and
/// that material written by hand (`wrap = "clamp"`, `wrap_v = "mirror"`, `filter = "nearest"`,
/// `repeat`, `offset`, `rotate_deg` = minus the rotation in degrees): the GLB, the data-URI
/// .gltf and the .gltf with its files beside it alike. And the extension's own example (offset
/// [0, 1], rotation pi/2, scale 1/2: "only the lower left quadrant of the source image") reads
/// only that quadrant: every quad pixel is its color.
#[test]
fn gltf_material_reads_as_written_by_hand() {
    let d = dir("gltf");
    let mut rng = fastrand::Rng::with_seed(9);
    let noise = image::RgbaImage::from_fn(16, 16, |_, _| {
        image::Rgba([rng.u8(..), rng.u8(..), rng.u8(..), 255])
    });
    noise.save(d.join("t.png")).unwrap();
    std::fs::write(d.join("quad.obj"), QUAD_OBJ).unwrap();
    let sampler = r#"{"wrapS": 33071, "wrapT": 33648, "minFilter": 9728, "magFilter": 9728}"#;
    let transform = r#"{"offset": [0.25, -0.5], "rotation": 0.3, "scale": [1.5, 2.0]}"#;
    let by_hand = quad_scene(
        &d,
        &format!(
            "shape = \"mesh\"\npath = \"quad.obj\"\nmaterial = {{ kind = \"texture\", texture = \"t\", \
             wrap = \"clamp\", wrap_v = \"mirror\", filter = \"nearest\", repeat = [1.5, 2.0], \
             offset = [0.25, -0.5], rotate_deg = {} }}",
            -(0.3f32.to_degrees())
        ),
    );
    let cpu = AnyBackend::Cpu(Cpu::new());
    let want = by_hand.render(&cpu).unwrap();
    let quad_pixels = want
        .pixels
        .iter()
        .filter(|p| **p != Vec3::new(1.0, 0.0, 1.0))
        .count();
    assert!(quad_pixels > 400, "{quad_pixels}");
    for how in [Holding::Glb, Holding::DataUri, Holding::Beside] {
        let path = write_gltf(
            &d,
            &format!("q{how:?}"),
            how,
            &png_bytes(&noise),
            sampler,
            transform,
        );
        let m = Mesh::load(&path).unwrap();
        assert_eq!(m.triangles(), 2);
        let name = path.file_name().unwrap().to_str().unwrap();
        let got = quad_scene(
            &d,
            &format!("shape = \"mesh\"\npath = \"{name}\"\nmaterial = {{ kind = \"mesh\" }}"),
        );
        let (max, _) = got.render(&cpu).unwrap().error(&want);
        println!("glTF {how:?}: vs the material by hand, max diff {max:e} over {quad_pixels} quad pixels");
        assert_eq!(max, 0.0, "{how:?}");
    }
    // The extension's example on a texture whose lower left quadrant is red, the rest blue.
    let quads = image::RgbaImage::from_fn(16, 16, |x, y| {
        image::Rgba(if x < 8 && y >= 8 {
            [255, 0, 0, 255]
        } else {
            [0, 0, 255, 255]
        })
    });
    let example = r#"{"offset": [0, 1], "rotation": 1.57079632679, "scale": [0.5, 0.5]}"#;
    let clamp = r#"{"wrapS": 33071, "wrapT": 33071, "minFilter": 9728, "magFilter": 9728}"#;
    let path = write_gltf(
        &d,
        "example",
        Holding::Glb,
        &png_bytes(&quads),
        clamp,
        example,
    );
    let name = path.file_name().unwrap().to_str().unwrap();
    let img = quad_scene(
        &d,
        &format!("shape = \"mesh\"\npath = \"{name}\"\nmaterial = {{ kind = \"mesh\" }}"),
    )
    .render(&cpu)
    .unwrap();
    let red = img
        .pixels
        .iter()
        .filter(|p| **p == Vec3::new(1.0, 0.0, 0.0))
        .count();
    let other = img
        .pixels
        .iter()
        .filter(|p| **p != Vec3::new(1.0, 0.0, 0.0) && **p != Vec3::new(1.0, 0.0, 1.0))
        .count();
    println!("KHR_texture_transform's example: {red} pixels red (the lower left quadrant), {other} other");
    assert!(red > 400 && other == 0, "{red} red, {other} other");
    std::fs::remove_dir_all(&d).ok();
}
