//! `texsample mipmap`: the mip chain of a 2D texture, each level as a .npy.

use crate::args::{choose_backend, BackendChoice, MipmapArgs};
use crate::io::{keep_channels, load_texture};
use crate::npy;
use crate::Error;
use std::time::Instant;
use texsample::prelude::*;

pub fn mipmap(a: MipmapArgs) -> Result<(), Error> {
    let t0 = Instant::now();
    let choice: BackendChoice = a.backend.parse()?;
    let tex = load_texture(&a.texture)?;
    let b = choose_backend(choice)?;
    let t1 = Instant::now();
    let chain = b.mip_chain_2d(&tex)?;
    let secs = t1.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out_dir).map_err(|e| {
        texsample::Error::io(
            format!("cannot make directory '{}'", a.out_dir.display()),
            e,
        )
    })?;
    let ch = tex.format().channels();
    for (k, l) in chain.levels().iter().enumerate() {
        let v: Vec<glam::Vec4> = (0..l.height())
            .flat_map(|y| (0..l.width()).map(move |x| (x, y)))
            .map(|(x, y)| l.texel(x, y).expect("inside the level"))
            .collect();
        let shape = [l.height() as u64, l.width() as u64, ch as u64];
        let path = a.out_dir.join(format!("level_{k}.npy"));
        npy::write_f32_shaped(&path, &keep_channels(&v, ch), &shape)?;
    }
    eprintln!("backend: {}", b.describe());
    eprintln!(
        "mip chain: {} levels, {}x{} to 1x1, {} ({} bytes stored); build: {secs:.6} s; total: {:.6} s",
        chain.levels().len(),
        tex.width(),
        tex.height(),
        tex.format().name(),
        chain.bytes(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
