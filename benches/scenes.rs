//! The shipped scenes (`scenes/*.toml`) rendered through the library, planned at budgets
//! 1e-1 .. 1e-4 (max RGB error against the full-precision render: rgba32float, bilinear, 24-bit
//! weights, level 0, seamless), all in one run: the lookups' time planned and at full
//! precision (each variant the fastest of >= 3 runs over >= 20 ms, measured alike in the same
//! call), the image error, the texture memory, and what each material chose. The ray cast and
//! shading run on the CPU and are the same for every plan: the full render's wall time is given
//! once a scene.
//!
//! `cargo bench --bench scenes`; variants are planned on the CPU (all threads) and, where a
//! hardware GPU opens (not a software one, not with `TEXSAMPLE_BENCH_CPU_ONLY=1`), on the GPU.
//! Writes `bench-results/scenes.{md,json,png}` and `scenes-plan.txt` (the brick torus's plan
//! at 1e-2, every candidate); `TEXSAMPLE_BENCH_QUICK=1` writes under `target/bench-quick/`.

mod common;

use std::fmt::Write as _;
use texsample::scene::{Image, Scene};
use texsample::{AnyBackend, Cpu, Gpu, Metric};

const SCENES: [&str; 5] = [
    "brick_torus",
    "carved_volume",
    "stripes",
    "cube_room",
    "spheremap",
];
const BUDGETS: [f64; 4] = [1e-1, 1e-2, 1e-3, 1e-4];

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
        "# Scenes: planned lookups at budgets 1e-1 .. 1e-4\n\nCPU: {} ({threads} threads); GPU: \
         {gpu_name}. One run: `cargo bench --bench scenes`. Budget: the max RGB error of each \
         material's pixels against the full-precision render (three pixels in four to choose, \
         every fourth held out); lookups: the bulk lookups' time, planned and full precision, \
         measured alike in the same call (the fastest of >= 3 runs over >= 20 ms each); ray \
         cast and shading are the same for every plan (the full render's wall time, median of \
         3, is in the first column).\n",
        common::cpu_name()
    )
    .unwrap();
    writeln!(
        md,
        "| scene (full render) | budget | lookups planned ms | full ms | speedup | image max err | image rms err | texture KiB planned / full | choices |\n|---|---|---|---|---|---|---|---|---|"
    )
    .unwrap();
    let mut json = String::from("{\n  \"rows\": [\n");
    let mut renders = Vec::new();
    let mut extra = None;
    let mut plan_text = String::new();
    let mut first = true;
    for name in SCENES {
        let scene = Scene::load(std::path::Path::new(&format!("scenes/{name}.toml"))).unwrap();
        let (render_s, _, _) = common::wall_median(|| {
            scene.render(&backends[0]).unwrap();
        });
        renders.push(scene.render(&backends[0]).unwrap());
        for budget in BUDGETS {
            let r = scene
                .render_planned(&backends, budget, Metric::Max)
                .unwrap();
            let choices: Vec<String> = r
                .plans
                .iter()
                .map(|p| match p.choice {
                    Some(c) => {
                        let v = c;
                        format!(
                            "{}: {} {}{} L{} {}{}",
                            p.name.split(':').next().unwrap_or(""),
                            v.format.name(),
                            v.filter.name(),
                            if v.filter == texsample::Filter::Linear {
                                format!(" {}-bit", v.weight_bits)
                            } else {
                                String::new()
                            },
                            v.level,
                            v.backend.name(),
                            if c.seamless { " seamless" } else { "" }
                        )
                    }
                    None => format!("{}: exact", p.name.split(':').next().unwrap_or("")),
                })
                .collect();
            let (p_ms, f_ms) = (r.lookup_secs.0 * 1e3, r.lookup_secs.1 * 1e3);
            writeln!(
                md,
                "| {name} ({:.1} ms) | {budget:.0e} | {p_ms:.3} | {f_ms:.3} | {:.2}x | {:.2e} | {:.2e} | {:.0} / {:.0} | {} |",
                render_s * 1e3,
                f_ms / p_ms.max(1e-9),
                r.image_error.0,
                r.image_error.1,
                r.texture_bytes.0 as f64 / 1024.0,
                r.texture_bytes.1 as f64 / 1024.0,
                choices.join("; ")
            )
            .unwrap();
            write!(
                json,
                "{}    {{\"scene\": \"{name}\", \"budget\": {budget:e}, \"render_ms\": {:.3}, \"lookups_planned_ms\": {p_ms:.4}, \"lookups_full_ms\": {f_ms:.4}, \"image_max_err\": {:e}, \"image_rms_err\": {:e}, \"texture_bytes_planned\": {}, \"texture_bytes_full\": {}}}",
                if first { "" } else { ",\n" },
                render_s * 1e3,
                r.image_error.0,
                r.image_error.1,
                r.texture_bytes.0,
                r.texture_bytes.1
            )
            .unwrap();
            first = false;
            if name == "brick_torus" && budget == 1e-2 {
                plan_text = r.table();
            }
            if name == "cube_room" && budget == 1e-1 {
                extra = Some(r.image.clone());
            }
            eprintln!(
                "{name} {budget:e}: {p_ms:.3} ms vs {f_ms:.3} ms, max err {:.2e}",
                r.image_error.0
            );
        }
    }
    json.push_str("\n  ]\n}\n");
    renders.extend(extra);
    writeln!(
        md,
        "\nPicture (`scenes.png`): the five scenes at full precision, and last the cube room \
         planned at 1e-1 (its row says what each material chose)."
    )
    .unwrap();
    print!("{md}");
    let dir = common::out_dir(quick);
    std::fs::write(dir.join("scenes.md"), &md).unwrap();
    std::fs::write(dir.join("scenes.json"), &json).unwrap();
    std::fs::write(dir.join("scenes-plan.txt"), &plan_text).unwrap();
    montage(&renders, 3)
        .save_png(&dir.join("scenes.png"))
        .unwrap();
    eprintln!(
        "wrote {}/scenes.{{md,json,png}}, scenes-plan.txt",
        dir.display()
    );
}
