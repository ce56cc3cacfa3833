//! `texsample render`: a scene file cast on the CPU, its materials looked up in bulk, the image
//! written; with `--max-error`, each material's lookup planned under the budget.

use crate::args::{choose_backend, BackendChoice, RenderArgs};
use crate::Error;
use std::time::Instant;
use texsample::scene::Scene;
use texsample::{AnyBackend, Backend, Cpu, Gpu, Metric};

/// The image as the PNG `--linear` asks for: sRGB-encoded, or the linear values.
fn save(image: &texsample::scene::Image, a: &RenderArgs) -> Result<(), Error> {
    if a.linear {
        image.save_png_linear(&a.out)?;
    } else {
        image.save_png(&a.out)?;
    }
    Ok(())
}

pub fn render(a: RenderArgs) -> Result<(), Error> {
    let metric: Metric = a.metric.parse()?;
    let choice: BackendChoice = a.backend.parse()?;
    let t0 = Instant::now();
    let scene = Scene::load(&a.scene)?;
    let made = t0.elapsed().as_secs_f64();
    if let Some(k) = a.reference {
        let t = Instant::now();
        let image = scene.render_reference(k)?;
        let secs = t.elapsed().as_secs_f64();
        save(&image, &a)?;
        eprintln!(
            "{}x{}: reference ({k} x {k} rays a pixel, f64) in {secs:.3} s; written to {}",
            image.width,
            image.height,
            a.out.display()
        );
        return Ok(());
    }
    let Some(budget) = a.max_error else {
        let b = choose_backend(choice)?;
        let t = Instant::now();
        let image = scene.render_samples(&b, a.samples)?;
        let secs = t.elapsed().as_secs_f64();
        save(&image, &a)?;
        eprintln!("backend: {}", b.describe());
        eprintln!(
            "{}x{}, {k} x {k} samples a pixel: textures made in {made:.3} s, rendered in {secs:.3} s; written to {}",
            image.width,
            image.height,
            a.out.display(),
            k = a.samples.clamp(1, 64),
        );
        if a.measure {
            let k = texsample::scene::REFERENCE_K;
            let t = Instant::now();
            let truth = scene.render_reference(k)?;
            let (max, rms) = image.error(&truth);
            println!(
                "error vs reference ({k} x {k}): max {max:.3e}, rms {rms:.3e} (reference in {:.2} s)",
                t.elapsed().as_secs_f64()
            );
        }
        return Ok(());
    };
    // Planning: the CPU, and the GPU where one opens unless --backend cpu.
    let mut backends = vec![AnyBackend::Cpu(Cpu::new())];
    if choice != BackendChoice::Cpu {
        match Gpu::new() {
            Ok(g) => backends.push(AnyBackend::Gpu(g)),
            Err(e) if choice == BackendChoice::Gpu => return Err(e.into()),
            Err(_) => {}
        }
    }
    if choice == BackendChoice::Gpu {
        backends.swap(0, 1);
    }
    let t = Instant::now();
    let cache = if a.no_cache {
        None
    } else {
        crate::plan::cache_path()
    };
    let r = scene
        .plan_table_cached(&backends, cache.as_deref())?
        .choose(budget, metric)?;
    let secs = t.elapsed().as_secs_f64();
    print!("{}", r.table());
    save(&r.image, &a)?;
    eprintln!(
        "{} budget {budget:e}: planned in {secs:.3} s (textures made in {made:.3} s); written to {}",
        metric.name(),
        a.out.display()
    );
    Ok(())
}
