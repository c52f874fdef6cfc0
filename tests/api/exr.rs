//! OpenEXR output (feature `exr`): the texture's linear floats written and read back unchanged.
#![cfg(feature = "exr")]

use caustics::bake::CausticTexture;
use caustics::scene::ObjectId;
use caustics::scene::{Material, Scene, surfaces};
use glam::Vec2;
use image::{Rgb, Rgb32FImage};

fn floor() -> ObjectId {
    let mut scene = Scene::new();
    scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap())
}

#[test]
fn exr_keeps_every_float_of_the_texture() {
    // Values an 8-bit or shared-exponent file would lose: tiny, huge, unequal channels, zero.
    let (w, h) = (7u32, 3u32);
    let image = Rgb32FImage::from_fn(w, h, |x, y| {
        let i = (y * w + x) as f32;
        Rgb([
            1e-6 * (i + 1.0),
            1234.5678 + i * 0.001,
            if (x + y) % 2 == 0 { 0.0 } else { 0.1 + i },
        ])
    });
    let texture = CausticTexture::from_image(image.clone(), floor());
    let path = std::env::temp_dir().join(format!("caustics-exr-{}.exr", std::process::id()));
    texture.save_exr(&path).unwrap();
    let back = image::open(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(
        back.color(),
        image::ColorType::Rgb32F,
        "three float channels"
    );
    let back = back.into_rgb32f();
    assert_eq!(back.dimensions(), (w, h));
    for (x, y, p) in image.enumerate_pixels() {
        assert_eq!(back.get_pixel(x, y).0, p.0, "texel ({x}, {y})");
    }
}

#[test]
fn exr_to_a_missing_directory_is_an_image_error() {
    let texture = CausticTexture::black(floor(), 2, 2);
    let path = std::env::temp_dir()
        .join(format!("caustics-no-such-dir-{}", std::process::id()))
        .join("t.exr");
    let e = texture.save_exr(&path).unwrap_err();
    assert!(
        matches!(&e, caustics::Error::Image { path: p, .. } if *p == path),
        "{e}"
    );
}
