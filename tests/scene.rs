//! Scenes (`src/scene/`): every shipped scene file renders, the GPU's image equals the CPU's, a
//! plain scene matches an independent shading formula, planned renders stay within budget
//! against the full-precision render, and bad files are one clear error.

mod common;

use glam::Vec3;
use std::path::Path;
use texsample::scene::Scene;
use texsample::{AnyBackend, Cpu, Error, Gpu, Metric};

const SCENES: [&str; 5] = [
    "brick_torus",
    "carved_volume",
    "stripes",
    "cube_room",
    "spheremap",
];

/// A file of `scenes/`: from the source tree, or (a test binary carried to another machine,
/// tools/device/) from the working directory.
fn shipped(name: &str) -> Scene {
    let file = format!("scenes/{name}.toml");
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join(&file);
    Scene::load(if built.exists() {
        &built
    } else {
        Path::new(&file)
    })
    .unwrap()
}

/// Every shipped scene renders on the CPU with objects in view (fewer than 95% background
/// pixels) and on the GPU to the same image: the lookups are bit-identical on lavapipe and the
/// rays and shading run on the CPU either way; 1e-6 leaves room for a GPU whose fma rounding
/// differs.
#[test]
fn shipped_scenes_render_alike_on_both_backends() {
    let cpu = AnyBackend::Cpu(Cpu::new());
    let gpu = common::gpu().map(|_| AnyBackend::Gpu(Gpu::new().unwrap()));
    for name in SCENES {
        let scene = shipped(name);
        let img = scene.render(&cpu).unwrap();
        let bg = img.pixels.iter().filter(|p| **p == img.pixels[0]).count();
        assert!(
            bg < img.pixels.len() * 95 / 100,
            "{name}: {bg} pixels like the corner"
        );
        if let Some(g) = &gpu {
            let on_gpu = scene.render(g).unwrap();
            let (max, _) = on_gpu.error(&img);
            eprintln!("{name}: GPU vs CPU image max diff {max:e}");
            assert!(max <= 1e-6, "{name}: {max}");
        }
    }
}

/// A sphere of one color under the scene's light: every pixel is the color times
/// `ambient + (1 - ambient) max(0, n . l)` with n the sphere's normal at the ray's hit,
/// computed here from the ray-sphere formula.
#[test]
fn plain_sphere_matches_the_shading_formula() {
    let scene = Scene::from_toml(
        r#"
        background = [0.0, 0.0, 0.0]
        [camera]
        eye = [0.0, 0.0, -3.0]
        target = [0.0, 0.0, 0.0]
        fov_deg = 40.0
        width = 40
        height = 30
        [light]
        direction = [0.0, 1.0, -1.0]
        ambient = 0.25
        [textures.gray]
        kind = "checker"
        size = 4
        cells = 1
        [[objects]]
        shape = "sphere"
        radius = 1.0
        material = { kind = "texture", texture = "gray" }
        "#,
        Path::new("."),
    )
    .unwrap();
    let img = scene.render(&AnyBackend::Cpu(Cpu::new())).unwrap();
    let albedo = Vec3::new(235.0, 235.0, 225.0) / 255.0; // one cell: the even color
    let (w, h) = (40.0f64, 30.0f64);
    let t = (20.0f64.to_radians()).tan();
    let l = glam::DVec3::new(0.0, 1.0, -1.0).normalize();
    let (mut hits, mut worst) = (0, 0.0f32);
    for (i, p) in img.pixels.iter().enumerate() {
        let (x, y) = ((i % 40) as f64 + 0.5, (i / 40) as f64 + 0.5);
        // Forward +z, right = forward x up = -x, up = +y.
        let d = glam::DVec3::new(
            -(2.0 * x / w - 1.0) * t * w / h,
            (1.0 - 2.0 * y / h) * t,
            1.0,
        )
        .normalize();
        let o = glam::DVec3::new(0.0, 0.0, -3.0);
        let b = o.dot(d);
        let disc = b * b - (o.dot(o) - 1.0);
        let want = if disc < 0.0 {
            Vec3::ZERO
        } else {
            hits += 1;
            let n = o + d * (-b - disc.sqrt());
            albedo * (0.25 + 0.75 * n.dot(l).max(0.0)) as f32
        };
        worst = worst.max((*p - want).abs().max_element());
    }
    eprintln!("{hits} sphere pixels, largest difference {worst:e}");
    assert!(hits > 200);
    // f32 shading of f32 texels: a few ulp.
    assert!(worst <= 1e-6, "{worst}");
}

/// Planned renders of the brick torus and the cube room at budgets 1e-1 .. 1e-4: the image
/// error against the full-precision render (measured here from the two images) is within the
/// budget, and a tight budget keeps every material at full precision or exactly equal.
#[test]
fn planned_renders_stay_within_budget() {
    let backends = [AnyBackend::Cpu(Cpu::new())];
    for name in ["brick_torus", "cube_room"] {
        let scene = shipped(name);
        for budget in [1e-1, 1e-2, 1e-3, 1e-4] {
            let r = scene
                .render_planned(&backends, budget, Metric::Max)
                .unwrap();
            let (max, rms) = r.image.error(&r.full);
            eprintln!(
                "{name} {budget:e}: image max {max:.2e} rms {rms:.2e}, {} of {} texture bytes",
                r.texture_bytes.0, r.texture_bytes.1
            );
            assert!(max <= budget, "{name} {budget:e}: {max:e}");
            // No candidate stores more than the full-precision variant does.
            assert!(r.texture_bytes.0 <= r.texture_bytes.1);
            for p in &r.plans {
                let Some(c) = p.choice else { continue };
                let row = p.candidates.iter().find(|r| r.variant == c).unwrap();
                assert!(row.error <= budget && row.holdout_error <= budget);
            }
        }
        let r = scene.render_planned(&backends, 0.0, Metric::Rms).unwrap();
        assert_eq!(
            r.image_error,
            (0.0, 0.0),
            "{name}: budget 0 is the full render"
        );
    }
    let stripes = shipped("stripes")
        .render_planned(&backends, 1e-3, Metric::Max)
        .unwrap();
    assert!(
        stripes.plans.iter().all(|p| p.choice.is_none()),
        "procedural: nothing to plan"
    );
}

/// Bad scene files: one clear error naming what to change.
#[test]
fn bad_scenes_are_clear_errors() {
    let base = r#"
        [camera]
        eye = [0.0, 0.0, -3.0]
        target = [0.0, 0.0, 0.0]
        fov_deg = 40.0
        width = WIDTH
        height = 8
    "#;
    // Top-level keys go before the [camera] table, array tables after it.
    let with = |w: &str, rest: &str| {
        let (top, tail) = if rest.starts_with("[[") {
            ("", rest)
        } else {
            (rest, "")
        };
        Scene::from_toml(
            &(top.to_string() + &base.replace("WIDTH", w) + tail),
            Path::new("."),
        )
        .err()
        .map(|e| e.to_string())
    };
    let sphere = "[[objects]]\nshape = \"sphere\"\nradius = 1.0\nmaterial = { kind = \"texture\", texture = \"nope\" }\n";
    let e = with("8", sphere).unwrap();
    assert!(e.contains("no 2D texture named 'nope'"), "{e}");
    let e = with("0", "objects = []\n").unwrap();
    assert!(e.contains("1 to 8192"), "{e}");
    let e = with("8", "objects = []\nfoo = 1\n").unwrap();
    assert!(e.contains("foo"), "{e}");
    let e = with("\"wide\"", "objects = []\n").unwrap();
    assert!(e.contains("line 7"), "{e}"); // where the bad value is
    eprintln!("{e}");
    let e = with(
        "8",
        "[[objects]]\nshape = \"cone\"\nmaterial = { kind = \"stripes\", omega = 1.0 }\n",
    )
    .unwrap();
    assert!(e.contains("cone"), "{e}");
    assert!(matches!(
        Scene::load(Path::new("/nonexistent/scene.toml")),
        Err(Error::Io(_))
    ));
    // A 1x1 image and an object of scale 0 render (to the background).
    let tiny = Scene::from_toml(
        &(base.replace("WIDTH", "1").replace("height = 8", "height = 1")
            + "[[objects]]\nshape = \"sphere\"\nradius = 1.0\nscale = 0.0\nmaterial = { kind = \"stripes\", omega = 1.0 }\n"),
        Path::new("."),
    )
    .unwrap();
    let img = tiny.render(&AnyBackend::Cpu(Cpu::new())).unwrap();
    assert_eq!(img.pixels.len(), 1);
    assert!(img.pixels[0].is_finite());
}
