//! Textures from image files: 8-bit formats become rgba8unorm, float formats rgba32float.

use texsample::{Format, Texture2d};

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("texsample-tex-{}-{name}", std::process::id()))
}

/// 8-bit color PNG and JPEG read as rgba8unorm-srgb (their bytes kept, decoded by the sRGB
/// table when read; alpha linear), gray PNG as rgba8unorm (linear).
#[test]
fn png_and_jpeg_become_rgba8unorm_srgb() {
    let img = image::RgbaImage::from_fn(5, 3, |x, y| {
        image::Rgba([x as u8 * 50, y as u8 * 100, 200, 128])
    });
    let p = tmp("a.png");
    img.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(
        (t.width(), t.height(), t.format()),
        (5, 3, Format::Rgba8UnormSrgb)
    );
    let d = texsample::conventions::srgb_decode(200);
    assert_eq!(
        t.texel(4, 2).unwrap(),
        glam::Vec4::new(d, d, d, 128.0 * texsample::cpu::common::INV_255)
    );
    // Gray PNG: gray copied to r, g, b; alpha 1.
    let g = image::GrayImage::from_fn(2, 2, |x, _| image::Luma([x as u8 * 255]));
    let p = tmp("g.png");
    g.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(t.format(), Format::Rgba8Unorm);
    assert_eq!(t.texel(1, 0).unwrap(), glam::Vec4::ONE);
    assert_eq!(t.texel(0, 1).unwrap(), glam::Vec4::new(0.0, 0.0, 0.0, 1.0));
    let rgb = image::RgbImage::from_fn(16, 8, |x, _| image::Rgb([x as u8 * 16, 0, 0]));
    let p = tmp("c.jpg");
    rgb.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(
        (t.width(), t.height(), t.format()),
        (16, 8, Format::Rgba8UnormSrgb)
    );
}

#[test]
fn exr_and_hdr_become_rgba32float() {
    let img = image::Rgba32FImage::from_fn(4, 2, |x, y| {
        image::Rgba([x as f32 * 10.5, y as f32 - 0.25, 1e-3, 0.5])
    });
    let p = tmp("a.exr");
    image::DynamicImage::ImageRgba32F(img).save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(
        (t.width(), t.height(), t.format()),
        (4, 2, Format::Rgba32Float)
    );
    assert_eq!(
        t.texel(3, 1).unwrap(),
        glam::Vec4::new(31.5, 0.75, 1e-3, 0.5)
    );
    let hdr = image::Rgb32FImage::from_fn(3, 3, |x, _| image::Rgb([x as f32 * 4.0, 1.0, 0.5]));
    let p = tmp("a.hdr");
    image::DynamicImage::ImageRgb32F(hdr).save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(t.format(), Format::Rgba32Float);
    let c = t.texel(2, 0).unwrap();
    // Radiance RGBE keeps 8 mantissa bits per channel.
    assert!(
        (c.x - 8.0).abs() < 0.05 && (c.y - 1.0).abs() < 0.01 && c.w == 1.0,
        "{c}"
    );
}

/// rgba16float storage: every one of the 65536 half bit patterns reads back (as the kernels
/// read it) exactly as the format's definition gives it (`reference::half_to_f64`, written from
/// the definition); and storing rounds to the nearest half, ties to even, checked against the
/// two neighbouring halves of 120,008 random and edge values in f64.
#[test]
fn rgba16float_reads_exactly_and_rounds_to_nearest_even() {
    use glam::Vec4;
    use texsample::reference::half_to_f64;
    let bits: Vec<u16> = (0..=u16::MAX).collect();
    let values: Vec<Vec4> = bits
        .chunks(4)
        .map(|c| Vec4::from_array([c[0], c[1], c[2], c[3]].map(|b| half_to_f64(b) as f32)))
        .collect();
    // Storing a half's own value is exact: the round trip keeps every finite half (and infinity).
    let t = Texture2d::from_rgba16f(values.len() as u32, 1, &values).unwrap();
    for (i, v) in values.iter().enumerate() {
        let got = t.texel(i as u32, 0).unwrap();
        for c in 0..4 {
            let (g, w) = (got[c], v[c]);
            assert!(
                g == w || (g.is_nan() && w.is_nan()),
                "half {:#06x}",
                bits[4 * i + c]
            );
        }
    }
    let mut rng = fastrand::Rng::with_seed(16);
    let mut inputs: Vec<f32> = (0..120_000)
        .map(|k| match k % 4 {
            0 => rng.f32() * 2.0 - 1.0,
            1 => (rng.f32() - 0.5) * 1.4e5,
            2 => (rng.f32() - 0.5) * 2f32.powi(-rng.i32(10..26)),
            _ => {
                // Exactly halfway between two neighbouring halves (ties).
                let b = rng.u16(0..0x7bff);
                ((half_to_f64(b) + half_to_f64(b + 1)) / 2.0) as f32
            }
        })
        .collect();
    inputs.extend([
        65504.0,
        65519.99,
        65520.0,
        -65520.0,
        1e-8,
        -0.0,
        2f32.powi(-25),
        0.1,
    ]);
    let v: Vec<Vec4> = inputs.chunks(4).map(Vec4::from_slice).collect();
    let t = Texture2d::from_rgba16f(v.len() as u32, 1, &v).unwrap();
    for (i, x) in inputs.iter().enumerate() {
        let got = t.texel(i as u32 / 4, 0).unwrap()[i % 4] as f64;
        let x = *x as f64;
        if got.is_infinite() {
            // Beyond 65504 + half an ulp (65520): infinity, as IEEE rounding gives.
            assert!(
                x.abs() >= 65520.0 && got.signum() == x.signum(),
                "{x} -> {got}"
            );
            continue;
        }
        // No half is nearer; at a tie, the even one (its last fraction bit clear).
        let hb = half::f16::from_f64(got).to_bits();
        let err = (got - x).abs();
        for nb in [hb.wrapping_add(1), hb.wrapping_sub(1)] {
            let n = half_to_f64(nb);
            if n.is_finite() {
                let en = (n - x).abs();
                assert!(
                    err < en || (err == en && hb & 1 == 0),
                    "{x} -> {got}, but {n} is nearer"
                );
            }
        }
    }
}
