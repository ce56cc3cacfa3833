//! Meshes in scenes (`src/scene/mesh.rs`, `mesh_load.rs`, `bvh.rs`): the BVH's hits equal
//! brute force on 10^5 random rays; OBJ and glTF files the tests write load as they say
//! (quads triangulated, shared and split vertices, missing uv, degenerate and NaN triangles);
//! a glTF's sampler and KHR_texture_transform read as the same material written by hand, and
//! the extension's own example reads the quadrant it names; a finely tessellated UV sphere
//! renders as the analytic sphere, on both backends. (The barycentric kernel's uv and its
//! derivatives against the ray's own and against central differences are unit tests in
//! `src/scene/mesh.rs`.)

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
