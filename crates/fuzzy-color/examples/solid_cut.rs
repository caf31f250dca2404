//! Scratch: per-pixel cost of the fused cut when every pixel passes.
use fuzzy_color::{BallScene, BallSceneConfig, FuzzyColorModel, ModelOptions, Selection};
use std::time::Instant;
fn main() {
    let scene = BallScene::new(BallSceneConfig::default()).unwrap();
    let (frame, truth) = scene.render(0);
    let roi = truth.roi(640, 480);
    let model =
        FuzzyColorModel::fit(&frame, Selection::Roi(roi), &ModelOptions::default()).unwrap();
    let c = model.colors()[0].centers();
    let rgb = fuzzy_color::lab_pixel_to_srgb(c);
    // Noise around the centre so the values differ.
    let mut x = 1u32;
    let img = image::RgbImage::from_fn(640, 480, |_, _| {
        x = x.wrapping_mul(1664525).wrapping_add(1013904223);
        let d = |s: u32| ((x >> s) & 3) as i16 - 1;
        image::Rgb([
            (rgb[0] as i16 + d(8)).clamp(0, 255) as u8,
            (rgb[1] as i16 + d(12)).clamp(0, 255) as u8,
            (rgb[2] as i16 + d(16)).clamp(0, 255) as u8,
        ])
    });
    let alpha = 0.1;
    let r = model.alpha_cut(&img, alpha).unwrap();
    println!("cut pixels {:?}", r.blob.map(|b| b.pixels));
    for _ in 0..3 {
        let t = Instant::now();
        for _ in 0..20 {
            std::hint::black_box(model.alpha_cut(&img, alpha).unwrap());
        }
        println!(
            "{:.2} ns/pixel",
            t.elapsed().as_secs_f64() * 1e9 / (20.0 * 640.0 * 480.0)
        );
    }
}
