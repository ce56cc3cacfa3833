//! The barycentric kernel's uv and footprint on a mesh (`mesh.rs`, `Scene::kernel_uv` in
//! `render.rs`) against the ray's own and against central differences.

use super::mesh::{kernel_footprints, KernelHit};
use crate::{AnyBackend, Cpu};
use glam::DVec2;

/// A quad tilted 60 degrees away from the camera (strong perspective: its far edge about
/// half as wide on screen), its uv repeated twice: for every camera hit, the barycentric
/// kernel's uv equals the ray's own (f64 ray-triangle barycentrics) within 1e-6 (the
/// kernel's f32 clip coordinates: a few ulps of the ~2 uv units; 2.5e-7 seen), and its
/// analytic derivatives equal the ray differentials' (Igehy's transfer, then least
/// squares on the triangle's dp/du, dp/dv: an independent derivation) within 1e-5
/// relative (the f32 vertices the kernel saw; 2.5e-7 seen), and central differences of the
/// kernel's own uv a quarter pixel apart within 1e-3 relative (the rational function's
/// curvature over the step, and f32 noise over 0.5 px; 2.1e-4 seen).
#[test]
fn kernel_uv_and_derivatives_match_the_ray_and_finite_differences() {
    let dir = std::env::temp_dir().join(format!("texsample-kernel-uv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("tilted.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 2 0\nvt 2 2\nvt 0 2\n\
         f 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let scene = super::Scene::from_toml(
        r#"
        [camera]
        eye = [0.0, 0.0, -2.2]
        target = [0.0, 0.0, 0.0]
        fov_deg = 60.0
        width = 64
        height = 48
        [textures.c]
        kind = "checker"
        size = 64
        cells = 8
        [[objects]]
        shape = "mesh"
        path = "tilted.obj"
        rotate_deg = [60.0, 0.0, 0.0]
        material = { kind = "texture", texture = "c" }
        "#,
        &dir,
    )
    .unwrap();
    let cast = scene.cast(1, false);
    let g = cast.groups.iter().find(|g| g.object == Some(0)).unwrap();
    let b = AnyBackend::Cpu(Cpu::new());
    let got = scene.kernel_uv(g, &b).unwrap();
    let (mut uv_err, mut d_err, mut fd_err, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
    let mesh = scene.meshes[0].as_ref().unwrap();
    let placed = super::shapes::Placed::new(&scene.file.objects[0], None);
    let cs = super::shapes::Rays::new(&scene.file.camera).clip_space();
    for (s, k) in g.samples.iter().zip(&got) {
        let Some([uv, dx, dy]) = k else { continue };
        n += 1;
        uv_err = uv_err.max((*uv - s.uv).abs().max_element());
        let scale = s.duvdx.length().max(s.duvdy.length());
        let rel = ((*dx - s.duvdx).length().max((*dy - s.duvdy).length())) / scale;
        d_err = d_err.max(rel);
        let h = 0.25;
        let at = |p: DVec2| {
            let hit = KernelHit {
                pixel: p,
                tri: s.tri.unwrap(),
                step: 1.0,
            };
            let r = kernel_footprints(&b, mesh, |q| placed.to_world(q), &cs, &[hit]);
            r.unwrap()[0].unwrap()[0]
        };
        let fx = (at(s.pixel + DVec2::X * h) - at(s.pixel - DVec2::X * h)) / (2.0 * h);
        let fy = (at(s.pixel + DVec2::Y * h) - at(s.pixel - DVec2::Y * h)) / (2.0 * h);
        fd_err = fd_err.max((fx - *dx).length().max((fy - *dy).length()) / scale);
    }
    println!(
        "kernel vs ray on {n} hits: uv {uv_err:.2e}, derivatives {d_err:.2e} relative; \
         vs central differences {fd_err:.2e} relative"
    );
    assert!(n > 500, "{n}");
    assert!(uv_err <= 1e-6 && d_err <= 1e-5 && fd_err <= 1e-3);
    std::fs::remove_dir_all(&dir).ok();
}
