//! Textures from image files: 8-bit formats become rgba8unorm, float formats rgba32float.

use texsample::{Format, Texture2d};

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("texsample-tex-{}-{name}", std::process::id()))
}

#[test]
fn png_and_jpeg_become_rgba8unorm() {
    let img = image::RgbaImage::from_fn(5, 3, |x, y| {
        image::Rgba([x as u8 * 50, y as u8 * 100, 200, 128])
    });
    let p = tmp("a.png");
    img.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(
        (t.width(), t.height(), t.format()),
        (5, 3, Format::Rgba8Unorm)
    );
    assert_eq!(
        t.texel(4, 2).unwrap(),
        glam::Vec4::new(200.0, 200.0, 200.0, 128.0) * texsample::cpu::common::INV_255
    );
    // Gray PNG: gray copied to r, g, b; alpha 1.
    let g = image::GrayImage::from_fn(2, 2, |x, _| image::Luma([x as u8 * 255]));
    let p = tmp("g.png");
    g.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(t.texel(1, 0).unwrap(), glam::Vec4::ONE);
    assert_eq!(t.texel(0, 1).unwrap(), glam::Vec4::new(0.0, 0.0, 0.0, 1.0));
    let rgb = image::RgbImage::from_fn(16, 8, |x, _| image::Rgb([x as u8 * 16, 0, 0]));
    let p = tmp("c.jpg");
    rgb.save(&p).unwrap();
    let t = Texture2d::open(&p).unwrap();
    assert_eq!(
        (t.width(), t.height(), t.format()),
        (16, 8, Format::Rgba8Unorm)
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
