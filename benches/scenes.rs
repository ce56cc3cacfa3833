//! The shipped scenes (`scenes/*.toml`) judged against their true image: the reference
//! (`Scene::render_reference`, 32 x 32 stratified rays a pixel in f64, box-filtered), its
//! convergence (16 x 16 vs 32 x 32; 32 vs 64 on the quick scenes), the default render (1 sample a pixel, footprints on), the
//! point-sampled one (bilinear, no mips: what the renderer did before footprints), and the
//! planned renders at RMS budgets 0.1, 0.05, 0.02 and max 0.2: the image error against the
//! reference, the lookups' time (each candidate the fastest of >= 5 runs over >= 20 ms,
//! measured alike in the same call), the texture memory, and what each material chose; all in
//! one run. The ray cast and shading run on the CPU and are the same for every plan.
//!
//! `cargo bench --bench scenes`; candidates are measured on the CPU (all threads) and, where a
//! hardware GPU opens (not a software one, not with `TEXSAMPLE_BENCH_CPU_ONLY=1`), on the GPU.
//! Writes `bench-results/scenes.{md,json,png}`, `scenes-plan.txt` (the grazing plane's plan at
//! RMS 0.02, every candidate) and `grazing.png` (the grazing plane: point sampled, trilinear,
//! anisotropic 16, planned at two budgets, the reference); `TEXSAMPLE_BENCH_QUICK=1` renders at
//! a quarter of the pixels and writes under `target/bench-quick/`.

mod common;

use std::fmt::Write as _;
use texsample::scene::{Image, Scene, SceneCandidate};
use texsample::{AnyBackend, Cpu, Filter, Gpu, Metric};

const SCENES: [&str; 7] = [
    "grazing_plane",
    "mirror_ball",
    "brick_torus",
    "carved_volume",
    "stripes",
    "cube_room",
    "spheremap",
];
const BUDGETS: [(Metric, f64); 4] = [
    (Metric::Rms, 0.1),
    (Metric::Rms, 0.05),
    (Metric::Rms, 0.02),
    (Metric::Max, 0.2),
];

/// Images side by side, `cols` a row, into one.
fn montage(images: &[Image], cols: usize) -> Image {
    let (w, h) = (images[0].width as usize, images[0].height as usize);
    let rows = images.len().div_ceil(cols);
    let mut pixels = vec![glam::Vec3::ONE; w * h * cols * rows];
    for (k, img) in images.iter().enumerate() {
        let (ox, oy) = ((k % cols) * w, (k / cols) * h);
        for y in 0..h {
            for x in 0..w {
                pixels[(oy + y) * w * cols + ox + x] = img.pixels[y * w + x];
            }
        }
    }
    Image {
        width: (w * cols) as u32,
        height: (h * rows) as u32,
        pixels,
    }
}

/// A scene, at a quarter of its pixels when quick.
fn load(name: &str, quick: bool) -> Scene {
    let path = format!("scenes/{name}.toml");
    let mut text = std::fs::read_to_string(&path).unwrap();
    if quick {
        let mut out = String::new();
        for l in text.lines() {
            let half = |l: &str, key: &str| {
                let v: u32 = l[key.len()..].trim().parse().unwrap();
                format!("{key} {}", v / 2)
            };
            if l.starts_with("width =") {
                out += &half(l, "width =");
            } else if l.starts_with("height =") {
                out += &half(l, "height =");
            } else {
                out += l;
            }
            out.push('\n');
        }
        text = out;
    }
    Scene::from_toml(&text, std::path::Path::new("scenes")).unwrap()
}

/// A plain 1-sample lookup of a given filtering for every stored material.
fn plain(mip: Option<Filter>, aniso: u32) -> impl Fn(&SceneCandidate) -> bool {
    move |c| {
        c.samples == 1
            && c.variant.is_some_and(|v| {
                v.mip_filter == mip
                    && v.max_aniso == aniso
                    && v.filter == Filter::Linear
                    && v.weight_bits == 24
                    && v.level == 0
                    && v.backend == texsample::BackendKind::Cpu
            })
    }
}

fn main() {
    let quick = common::flag("TEXSAMPLE_BENCH_QUICK");
    let mut backends = vec![AnyBackend::Cpu(Cpu::new())];
    let mut gpu_name = "none (CPU variants only)".to_string();
    if !common::flag("TEXSAMPLE_BENCH_CPU_ONLY") {
        match Gpu::new() {
            Ok(g) if !g.adapter().software => {
                gpu_name = g.adapter().to_string();
                backends.push(AnyBackend::Gpu(g));
            }
            Ok(g) => gpu_name = format!("{} is software: left out", g.adapter()),
            Err(e) => gpu_name = format!("none ({e})"),
        }
    }
    let threads = rayon::current_num_threads();
    let mut md = String::new();
    writeln!(
        md,
        "# Scenes against the reference image\n\nCPU: {} ({threads} threads); GPU: {gpu_name}. One \
         run: `cargo bench --bench scenes`{}. Errors: RGB against the reference (32 x 32 \
         stratified rays a pixel, every lookup in f64, box-filtered); each material's budget \
         holds on the pixels it chose by (three in four) and the held-out ones (every fourth). \
         Lookups: the bulk lookups' time of the image (every candidate timed in >= 4 interleaved \
         rounds, each a warm-up and >= 3 runs over >= 5 ms on >= 2^16 lookups, the fastest \
         counting); ray cast and shading are the same for every plan.\n",
        common::cpu_name(),
        if quick { " (quick: a quarter of the pixels)" } else { "" }
    )
    .unwrap();
    writeln!(
        md,
        "| scene | reference s | ref 16 vs 32 (32 vs 64) rms | point-sampled rms / max | default rms / max | default lookups ms | budget | planned rms / max | planned lookups ms | KiB planned / default | planning s | choices |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    .unwrap();
    let mut json = String::from("{\n  \"rows\": [\n");
    let mut graze_md = String::new();
    let mut plan_text = String::new();
    let mut grazing = Vec::new();
    let mut pictures = Vec::new();
    let mut first = true;
    for name in SCENES {
        let scene = load(name, quick);
        let t = std::time::Instant::now();
        let r32 = scene.render_reference(32).unwrap();
        let ref_s = t.elapsed().as_secs_f64();
        let conv = scene.render_reference(16).unwrap().error(&r32).1;
        // k against 2k for the planner's k, where the shapes are quick to cast.
        let conv64 = matches!(name, "grazing_plane" | "mirror_ball")
            .then(|| r32.error(&scene.render_reference(64).unwrap()).1);
        let t = std::time::Instant::now();
        let table = scene.plan_table(&backends).unwrap();
        let measure_s = t.elapsed().as_secs_f64();
        let point = table.image_with(plain(None, 1)).0.error(&r32);
        for (i, &(metric, budget)) in BUDGETS.iter().enumerate() {
            let r = match table.choose(budget, metric) {
                Ok(r) => r,
                Err(e) => {
                    writeln!(
                        md,
                        "| {name} | | | | | | {} {budget} | {e} | | | | |",
                        metric.name()
                    )
                    .unwrap();
                    continue;
                }
            };
            let choices: Vec<String> = r
                .plans
                .iter()
                .map(|p| {
                    format!(
                        "{}: {}",
                        p.name.split(':').next().unwrap_or(""),
                        p.chosen().describe()
                    )
                })
                .collect();
            let (p_ms, d_ms) = (r.lookup_secs.0 * 1e3, r.lookup_secs.1 * 1e3);
            let lead = if i == 0 {
                format!(
                    "{name} | {ref_s:.1} | {conv:.1e}{} | {:.3} / {:.2} | {:.3} / {:.2} | {d_ms:.2}",
                    conv64.map_or(String::new(), |c| format!(" ({c:.1e})")),
                    point.1, point.0, r.default_error.1, r.default_error.0
                )
            } else {
                " | | | | | ".to_string()
            };
            writeln!(
                md,
                "| {lead} | {} {budget} | {:.3} / {:.2} | {p_ms:.2} | {:.0} / {:.0} | {:.1} | {} |",
                metric.name(),
                r.image_error.1,
                r.image_error.0,
                r.texture_bytes.0 as f64 / 1024.0,
                r.texture_bytes.1 as f64 / 1024.0,
                measure_s,
                choices.join("; ")
            )
            .unwrap();
            write!(
                json,
                "{}    {{\"scene\": \"{name}\", \"metric\": \"{}\", \"budget\": {budget:e}, \"reference_s\": {ref_s:.3}, \"reference_16_vs_32_rms\": {conv:e}, \"reference_32_vs_64_rms\": {},  \"point_rms\": {:e}, \"point_max\": {:e}, \"default_rms\": {:e}, \"default_max\": {:e}, \"default_lookups_ms\": {d_ms:.4}, \"planned_rms\": {:e}, \"planned_max\": {:e}, \"planned_lookups_ms\": {p_ms:.4}, \"texture_bytes_planned\": {}, \"texture_bytes_default\": {}, \"measure_s\": {measure_s:.3}}}",
                if first { "" } else { ",\n" },
                metric.name(),
                conv64.map_or("null".to_string(), |c| format!("{c:e}")),
                point.1,
                point.0,
                r.default_error.1,
                r.default_error.0,
                r.image_error.1,
                r.image_error.0,
                r.texture_bytes.0,
                r.texture_bytes.1
            )
            .unwrap();
            first = false;
            if i == 0 {
                pictures.push(r.default.clone());
            }
            if name == "grazing_plane" {
                if budget == 0.02 && metric == Metric::Rms {
                    plan_text = r.table();
                }
                if metric == Metric::Rms && (budget == 0.05 || budget == 0.02) {
                    grazing.push((
                        format!("planned rms {budget}"),
                        r.image.clone(),
                        r.lookup_secs.0,
                    ));
                }
            }
            eprintln!(
                "{name} {} {budget}: planned rms {:.3e} max {:.3e}",
                metric.name(),
                r.image_error.1,
                r.image_error.0
            );
        }
        if name == "grazing_plane" {
            // The row: 1 spp bilinear / trilinear / aniso 16 / planned x2 / reference.
            let mut rows = Vec::new();
            for (label, mip, aniso) in [
                ("1 spp bilinear, no mips", None, 1),
                ("1 spp trilinear", Some(Filter::Linear), 1),
                ("1 spp anisotropic 16", Some(Filter::Linear), 16),
            ] {
                let (img, secs) = table.image_with(plain(mip, aniso));
                rows.push((label.to_string(), img, secs));
            }
            let mut all = rows;
            all.extend(std::mem::take(&mut grazing));
            writeln!(graze_md, "\nThe grazing plane (`grazing.png`, left to right, top to bottom):\n\n| render | rms vs reference | max | lookups ms |\n|---|---|---|---|").unwrap();
            for (label, img, secs) in &all {
                let (max, rms) = img.error(&r32);
                writeln!(
                    graze_md,
                    "| {label} | {rms:.4} | {max:.3} | {:.2} |",
                    secs * 1e3
                )
                .unwrap();
            }
            writeln!(
                graze_md,
                "| reference 32 x 32 (f64) | 0 | 0 | {:.0} (whole render) |\n",
                ref_s * 1e3
            )
            .unwrap();
            let mut imgs: Vec<Image> = all.into_iter().map(|(_, i, _)| i).collect();
            imgs.push(r32.clone());
            let dir = common::out_dir(quick);
            montage(&imgs, 3)
                .save_png(&dir.join("grazing.png"))
                .unwrap();
        }
    }
    json.push_str("\n  ]\n}\n");
    md += &graze_md;
    writeln!(
        md,
        "\nPicture (`scenes.png`): every scene's default render (1 sample a pixel, footprints on)."
    )
    .unwrap();
    print!("{md}");
    let dir = common::out_dir(quick);
    std::fs::write(dir.join("scenes.md"), &md).unwrap();
    std::fs::write(dir.join("scenes.json"), &json).unwrap();
    std::fs::write(dir.join("scenes-plan.txt"), &plan_text).unwrap();
    montage(&pictures, 3)
        .save_png(&dir.join("scenes.png"))
        .unwrap();
    eprintln!(
        "wrote {}/scenes.{{md,json,png}}, scenes-plan.txt, grazing.png",
        dir.display()
    );
}
