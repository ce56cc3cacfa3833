//! Scenes (`src/scene/`): every shipped scene file renders, the GPU's image equals the CPU's, a
//! plain scene matches an independent shading formula, the reference converges and footprints
//! bring the render closer to it than point sampling, planned renders stay within budget
//! against the reference (held-out pixels included), tighter budgets are never cheaper, the
//! planner holds still across fresh measurements, and bad files are one clear error. (The
//! footprints' derivatives against finite differences are unit tests in
//! `src/scene/footprint.rs`.)

use crate::common;

use glam::Vec3;
use std::path::Path;
use texsample::scene::Scene;
use texsample::{AnyBackend, Cpu, Error, Gpu, Metric};

const SCENES: [&str; 7] = [
    "brick_torus",
    "carved_volume",
    "stripes",
    "cube_room",
    "spheremap",
    "grazing_plane",
    "mirror_ball",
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

/// The reference converges: on the grazing plane (the slowest to converge: every texel of the
/// pattern under the far pixels) and the mirror ball, the planner's 32 x 32 reference is within
/// 0.005 RMS of the 64 x 64 one (a quarter of the tightest RMS budget judged by it here), and
/// closer to it than the 16 x 16 one is (the error falls with k). Footprints (the default
/// render) are closer to the reference than point sampling (1 sample a pixel, bilinear, no
/// mips: what the renderer did before), on the grazing plane by at least 4x.
#[test]
fn reference_converges_and_footprints_beat_point_sampling() {
    let cpu = AnyBackend::Cpu(Cpu::new());
    for (name, gain) in [("grazing_plane", 4.0), ("mirror_ball", 1.0)] {
        let scene = common::shipped_at(name, 96, 54);
        let r16 = scene.render_reference(16).unwrap();
        let r32 = scene.render_reference(32).unwrap();
        let r64 = scene.render_reference(64).unwrap();
        let (_, c16) = r16.error(&r64);
        let (_, c32) = r32.error(&r64);
        let table = scene.plan_table(std::slice::from_ref(&cpu)).unwrap();
        let (_, default) = table.choose(f64::MAX, Metric::Rms).unwrap().default_error;
        // Point sampling: bilinear on the base level, 1 sample a pixel, for every material
        // that stores a texture (what the renderer did before footprints).
        let point = table.image_with(|c| {
            c.samples == 1
                && c.variant.is_some_and(|v| {
                    v.mip_filter.is_none()
                        && v.filter == texsample::Filter::Linear
                        && v.weight_bits == 24
                        && v.level == 0
                })
        });
        let (_, point) = point.0.error(&r32);
        eprintln!(
            "{name}: reference rms vs 64 x 64: 16 x 16 {c16:.2e}, 32 x 32 {c32:.2e}; against the \
             32 x 32: default (footprints) rms {default:.3e}, point-sampled rms {point:.3e}"
        );
        assert!(c32 < 0.005 && c32 < c16, "{name}: {c32:e} vs {c16:e}");
        assert!(
            default * gain <= point,
            "{name}: {default:e} vs point {point:e}"
        );
    }
}

/// Planned renders of three scenes (a grazing plane, the brick torus, the mirror ball) at
/// budgets 0.1, 0.05, 0.02 (RMS) and 0.2 (max): the image's error against the reference
/// (measured here from the two images) is within budget, every material's choice is within
/// it on the pixels chosen by and on the held-out pixels, and a tighter budget is never
/// cheaper (its throughput is at most the looser one's times 1 + the tie tolerance: the looser
/// choice is within the tolerance of the looser fastest, which is at least as fast as any
/// candidate the tighter budget keeps).
#[test]
fn planned_renders_stay_within_budget_against_the_reference() {
    let backends = [AnyBackend::Cpu(Cpu::new())];
    for name in ["grazing_plane", "brick_torus", "mirror_ball"] {
        let scene = common::shipped_at(name, 160, 90);
        let table = scene.plan_table(&backends).unwrap();
        for (metric, budgets) in [
            (Metric::Rms, &[0.1, 0.05, 0.02][..]),
            (Metric::Max, &[0.2][..]),
        ] {
            let mut last: Option<texsample::scene::PlannedRender> = None;
            for &budget in budgets {
                let r = table.choose(budget, metric).unwrap();
                let (max, rms) = r.image.error(&r.reference);
                let got = if metric == Metric::Max { max } else { rms };
                eprintln!(
                    "{name} {} {budget}: image max {max:.3e} rms {rms:.3e}; default max {:.3e} rms {:.3e}; {} bytes",
                    metric.name(), r.default_error.0, r.default_error.1, r.texture_bytes.0
                );
                assert!(got <= budget, "{name} {budget}: {got:e}");
                for (i, p) in r.plans.iter().enumerate() {
                    let c = p.chosen();
                    eprintln!(
                        "  {}: {} ({:.2e} / {:.2e})",
                        p.name,
                        c.describe(),
                        c.error,
                        c.holdout_error
                    );
                    assert!(c.error <= budget && c.holdout_error <= budget, "{}", p.name);
                    if let Some(l) = &last {
                        let lc = l.plans[i].chosen();
                        assert!(
                            c.mpx_per_s <= lc.mpx_per_s * (1.0 + p.tolerance) + 1e-12,
                            "{name} {}: tighter {budget} took {} at {} Mpx/s, looser {} at {}",
                            p.name,
                            c.describe(),
                            c.mpx_per_s,
                            lc.describe(),
                            lc.mpx_per_s
                        );
                    }
                }
                last = Some(r);
            }
        }
        // Below what any candidate reaches: Error::Budget with the best reachable error.
        match table.choose(1e-7, Metric::Max) {
            Err(Error::Budget { best, .. }) => assert!(best > 1e-7),
            other => panic!("{name}: {other:?}"),
        }
    }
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
        Err(Error::Io { .. })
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

/// A texture material's own filter overrides the default render's: `filter = "linear"` is the
/// point-sampled image (bilinear, no mips) and `filter = "aniso", max_aniso = 4` the
/// anisotropic-4 one, pixel for pixel the plan table's candidates of the unmodified scene.
#[test]
fn material_filter_overrides_the_default() {
    let cpu = AnyBackend::Cpu(Cpu::new());
    let plain = common::shipped_at("grazing_plane", 64, 36);
    let table = plain.plan_table(std::slice::from_ref(&cpu)).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/grazing_plane.toml"
    ))
    .unwrap()
    .replace("width = 320", "width = 64")
    .replace("height = 180", "height = 36");
    for (spec, mip, aniso) in [
        ("filter = \"linear\"", None, 1),
        (
            "filter = \"aniso\", max_aniso = 4",
            Some(texsample::Filter::Linear),
            4,
        ),
    ] {
        let t = text.replace(
            "repeat = [200.0, 200.0] }",
            &format!("repeat = [200.0, 200.0], {spec} }}"),
        );
        let scene = Scene::from_toml(&t, Path::new(".")).unwrap();
        let got = scene.render(&cpu).unwrap();
        let (want, _) = table.image_with(|c| {
            c.samples == 1
                && c.variant.is_some_and(|v| {
                    v.mip_filter == mip
                        && v.max_aniso == aniso
                        && v.filter == texsample::Filter::Linear
                        && v.weight_bits == 24
                        && v.level == 0
                        && v.format == texsample::Format::Rgba8Unorm
                })
        });
        let (max, _) = got.error(&want);
        eprintln!("{spec}: max difference to the candidate's image {max:e}");
        assert_eq!(max, 0.0, "{spec}");
    }
}

/// A latitude-longitude panorama file as a scene's environment (`kind = "latlong"`): the sky
/// (upper half, blue) above the ground (lower half, brown) behind a mirror ball and as the
/// background. The camera looks along +z at the horizon: background pixels above the image's
/// middle see the sky's color and below it the ground's, within the trilinear cube lookup's
/// blend at the horizon (rows within 4 of the middle are left out); the ball reflects both.
#[test]
fn latlong_panorama_as_the_environment() {
    let dir = std::env::temp_dir().join(format!("texsample-latlong-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (sky, ground) = ([60u8, 120, 220], [120u8, 80, 40]);
    let img = image::RgbImage::from_fn(128, 64, |_, y| {
        image::Rgb(if y < 32 { sky } else { ground })
    });
    img.save(dir.join("sky.png")).unwrap();
    let scene = Scene::from_toml(
        r#"
        background = { environment = "sky" }
        [camera]
        eye = [0.0, 0.0, -3.0]
        target = [0.0, 0.0, 1.0]
        fov_deg = 60.0
        width = 48
        height = 32
        [textures.sky]
        kind = "latlong"
        path = "sky.png"
        size = 32
        [[objects]]
        shape = "sphere"
        radius = 0.5
        material = { kind = "mirror", environment = "sky" }
        "#,
        &dir,
    )
    .unwrap();
    let out = scene.render(&AnyBackend::Cpu(Cpu::new())).unwrap();
    // An 8-bit color PNG reads as sRGB: its colors in linear light.
    let c = |rgb: [u8; 3]| Vec3::from_array(rgb.map(texsample::conventions::srgb_decode));
    let (sky, ground) = (c(sky), c(ground));
    let (mut worst, mut n) = (0.0f32, 0);
    for (i, p) in out.pixels.iter().enumerate() {
        let (x, y) = (i % 48, i / 48);
        let inside = (x as i32 - 24).abs() < 8 && (y as i32 - 16).abs() < 8; // the ball
        if inside || (y as i32 - 16).abs() <= 4 {
            continue;
        }
        let want = if y < 16 { sky } else { ground };
        worst = worst.max((*p - want).abs().max_element());
        n += 1;
    }
    let center = out.pixels[16 * 48 + 24];
    println!("lat-long background: {n} pixels within {worst:.2e} of the panorama's colors; the ball's center reflects {center:?}");
    assert!(worst <= 1e-5, "{worst}");
    // The ball's center reflects the view straight back (-z, the horizon): a blend of both.
    assert!(
        center.cmpge(sky.min(ground) - 1e-3).all() && center.cmple(sky.max(ground) + 1e-3).all()
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `scenes/earth.toml`, the real asset (`bash scenes/assets/fetch.sh`; `.ci/run` fetches it and
/// sets TEXSAMPLE_REQUIRE_ASSETS=1, under which a missing asset fails instead of skipping):
/// renders on both backends to the same image (1e-6, as the shipped scenes), the globe shows
/// the map (its pixels vary: RMS spread > 0.05) and the sky too.
#[test]
fn earth_scene_with_its_real_asset() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets");
    let asset = ["2k_earth_daymap.jpg", "globe.obj"]
        .map(|f| dir.join(f))
        .into_iter()
        .find(|p| !p.exists())
        .unwrap_or_default();
    if asset != Path::new("") {
        if std::env::var("TEXSAMPLE_REQUIRE_ASSETS").as_deref() == Ok("1") {
            panic!(
                "TEXSAMPLE_REQUIRE_ASSETS=1 but {} is missing: run bash scenes/assets/fetch.sh",
                asset.display()
            );
        }
        eprintln!(
            "SKIPPED earth scene: {} is missing (bash scenes/assets/fetch.sh)",
            asset.display()
        );
        return;
    }
    let scene = shipped("earth");
    let img = scene.render(&AnyBackend::Cpu(Cpu::new())).unwrap();
    let spread = |px: &[Vec3]| {
        let mean = px.iter().copied().sum::<Vec3>() / px.len() as f32;
        (px.iter().map(|p| (*p - mean).length_squared()).sum::<f32>() / px.len() as f32).sqrt()
    };
    let (w, h) = (img.width as usize, img.height as usize);
    let region = |x0: usize, x1: usize| -> Vec<Vec3> {
        (h / 3..2 * h / 3)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| img.pixels[y * w + x])
            .collect()
    };
    let (globe, sky) = (
        spread(&region(w * 6 / 10, w * 8 / 10)),
        spread(&img.pixels[..w * h / 10]),
    );
    println!("earth: RMS spread of the globe's pixels {globe:.3}, of the sky's top rows {sky:.3}");
    assert!(globe > 0.05 && sky > 0.02);
    if common::gpu().is_some() {
        let on_gpu = scene.render(&AnyBackend::Gpu(Gpu::new().unwrap())).unwrap();
        let (max, _) = on_gpu.error(&img);
        println!("earth: GPU vs CPU image max diff {max:e}");
        assert!(max <= 1e-6);
    }
}
