//! Image bytes → a texture or an error, never a panic, and never an allocation beyond the
//! limits (libFuzzer's -rss_limit_mb and -malloc_limit_mb catch those).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(img) = inkwash_engine::setup::decode_image_bytes("fuzz.png", data) else {
        return;
    };
    let (w, h) = (img.width(), img.height());
    assert!(w > 0 && h > 0 && w <= inkwash_engine::setup::MAX_IMAGE_SIDE && h <= inkwash_engine::setup::MAX_IMAGE_SIDE);
    // Every way a user image is used: grey paper/turbulence (and the normal map derived from
    // the paper), a normal map, a stylize input.
    let grey = inkwash_engine::setup::grey_texture(&img);
    assert_eq!(grey.data.len(), w as usize * h as usize);
    let normals = inkwash_math::texture::paper_normals(&grey);
    assert_eq!(normals.data.len(), grey.data.len());
    let normal = inkwash_engine::setup::normal_texture(&img);
    assert_eq!(normal.data.len(), grey.data.len());
    let colour = inkwash_engine::setup::color_image(&img);
    assert!(colour.data.iter().all(|c| c.iter().all(|x| (0.0..=1.0).contains(x))));
});
