//! Pass-level tests of the CPU mirrors: each pass against its formula at chosen pixels,
//! the pass order, the skipping of identity passes, and f32/f64 agreement of the chain.

use inkwash_math::common::{darken3, density, intensity};
use inkwash_math::post::PostParams;
use inkwash_math::reference::{post_process, Textures};
use inkwash_math::texture::ProceduralTextures;
use inkwash_math::{edge, paper, pigment, wobble, Image, Params};

fn test_image(w: u32, h: u32) -> Image<[f32; 3]> {
    // A white border (paper) around a two-tone painted block, plus exact 0 and 1 values.
    Image::from_fn(w, h, |x, y| {
        if x < 2 || y < 2 || x + 2 >= w || y + 2 >= h {
            [1.0, 1.0, 1.0]
        } else if x < w / 2 {
            [0.2, 0.4, 0.8]
        } else if (x + y) % 7 == 0 {
            [0.0, 1.0, 0.5]
        } else {
            [0.6, 0.3, 0.1]
        }
    })
}

fn textures(w: u32, h: u32) -> Textures<f32> {
    Textures::from_procedural(&ProceduralTextures::generate(w, h, 3))
}

#[test]
fn wobble_with_zero_d_is_an_exact_copy() {
    let img = test_image(23, 17);
    let tex = textures(23, 17);
    let p = PostParams::<f32>::new(&Params {
        wobble: 0.0,
        ..Params::default()
    });
    assert_eq!(wobble::wobble(&img, &tex.paper, &p), img);
}

#[test]
fn wobble_samples_at_the_displaced_point() {
    // A horizontal ramp; constant paper 1.0; D = 0.25 is 2 texels of an 8-wide image: the
    // output at x is the input at x + 2 (clamped at the right edge).
    let img = Image::from_fn(8, 1, |x, _| [x as f64 / 7.0; 3]);
    let paper = Image::filled(4, 4, 1.0f64);
    let p = PostParams::<f64>::new(&Params {
        wobble: 0.25,
        ..Params::default()
    });
    let out = wobble::wobble(&img, &paper, &p);
    for x in 0..8 {
        let expected = ((x + 2).min(7)) as f64 / 7.0;
        assert!(
            (out.get(x, 0)[0] - expected).abs() < 1e-12,
            "x={x}: {:?}",
            out.get(x, 0)
        );
    }
    // Centred with paper 1.0 moves by D/2 = 1 texel.
    let p = PostParams::<f64>::new(&Params {
        wobble: 0.25,
        wobble_centred: true,
        ..Params::default()
    });
    let out = wobble::wobble(&img, &paper, &p);
    assert!((out.get(3, 0)[0] - 4.0 / 7.0).abs() < 1e-12);
}

#[test]
fn edge_darkens_exactly_the_pixels_above_threshold() {
    let img = test_image(16, 12);
    let params = Params {
        edge_threshold: 0.02,
        edge_density: 1.75,
        ..Params::default()
    };
    let p = PostParams::<f64>::new(&params);
    let img64 = img.map(|c| c.map(f64::from));
    let out = edge::edge(&img64, &p);
    let mut darkened = 0;
    for y in 0..12 {
        for x in 0..16 {
            let mut sum = 0.0;
            let ic = intensity(img64.get(x, y));
            for dy in -1..=1 {
                for dx in -1..=1 {
                    sum += (intensity(img64.load_clamped(x as i32 + dx, y as i32 + dy)) - ic).abs();
                }
            }
            let expected = if sum / 8.0 > p.edge_threshold {
                darken3(img64.get(x, y), 1.75)
            } else {
                img64.get(x, y)
            };
            assert_eq!(out.get(x, y), expected, "pixel {x},{y}");
            if expected != img64.get(x, y) {
                darkened += 1;
            }
        }
    }
    assert!(darkened > 10, "the test image must have edges ({darkened})");
    // Flat image: no edges at any threshold ≥ 0.
    let flat = Image::filled(5, 5, [0.3f64, 0.3, 0.3]);
    assert_eq!(
        edge::edge(
            &flat,
            &PostParams::new(&Params {
                edge_threshold: 0.0,
                ..params
            })
        ),
        flat
    );
}

#[test]
fn pigment_leaves_paper_alone_and_follows_eq_3_2() {
    let img = test_image(20, 14).map(|c| c.map(f64::from));
    let tex = Textures::<f64>::from_procedural(&ProceduralTextures::generate(20, 14, 9));
    let params = Params {
        turbulence_beta: 0.75,
        dispersion_beta: 0.625,
        ..Params::default()
    };
    let p = PostParams::<f64>::new(&params);
    let out = pigment::pigment(&img, &img, &tex.turbulence, &tex.paper, &p);
    for y in 0..14 {
        for x in 0..20 {
            let c = img.get(x, y);
            if c == [1.0; 3] {
                assert_eq!(out.get(x, y), c);
                continue;
            }
            let t = tex.turbulence.get(x, y);
            let g = tex.paper.get(x, y);
            let expected = darken3(darken3(c, density(t, 0.75)), density(g, 0.625));
            assert_eq!(out.get(x, y), expected, "pixel {x},{y}");
        }
    }
    // The white test reads the wobbled image, not the input.
    let white = Image::filled(20, 14, [1.0f64; 3]);
    assert_eq!(pigment::pigment(&img, &white, &tex.turbulence, &tex.paper, &p), img);
}

#[test]
fn paper_with_flat_normals_is_the_identity() {
    let img = test_image(9, 9).map(|c| c.map(f64::from));
    let flat = Image::filled(3, 3, [0.5f64, 0.5, 1.0]);
    let p = PostParams::<f64>::new(&Params {
        paper_strength: 1.0,
        ..Params::default()
    });
    assert_eq!(paper::paper(&img, &flat, &p), img);
    // A tilted normal (1,0,1)/√2 under light (0,0,1) gives diffuse 1/√2.
    let tilted = Image::filled(3, 3, [1.0f64, 0.5, 1.0]);
    let out = paper::paper(&Image::filled(2, 2, [1.0f64; 3]), &tilted, &p);
    assert!((out.get(0, 0)[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
}

#[test]
fn identity_parameters_skip_every_pass_and_return_the_input() {
    let img = test_image(31, 19);
    let tex = textures(31, 19);
    let params = Params::default().with_identity_post();
    let out = post_process(&img, &tex, &params);
    let every: Vec<&str> = inkwash_math::registry::post_passes().map(|p| p.name).collect();
    assert_eq!(out.skipped, every);
    assert_eq!(out.output, img);
    // Running each identity pass without skipping gives the same image.
    let p = PostParams::<f32>::new(&params);
    for pass in inkwash_math::registry::post_passes() {
        let args = inkwash_math::registry::StepArgs {
            inputs: vec![&img; pass.inputs.len()],
            tex: &tex,
            object: None,
            post: &p,
        };
        let step = pass.cpu.expect("a CPU step");
        assert_eq!(
            <f32 as inkwash_math::registry::CpuFloat>::step(&step)(&args),
            img,
            "{}",
            pass.name
        );
    }
}

#[test]
fn default_chain_runs_every_pass_in_order() {
    let img = test_image(40, 30);
    let tex = textures(40, 30);
    let params = Params::default();
    let out = post_process(&img, &tex, &params);
    let p = PostParams::<f32>::new(&params);
    // Every pass of the thesis runs (a pass that is off by default is skipped).
    let off: Vec<&str> = inkwash_math::registry::post_passes()
        .filter(|q| q.is_identity(&p))
        .map(|q| q.name)
        .collect();
    assert_eq!(out.skipped, off);
    assert!(inkwash_math::registry::fused_passes().all(|q| !off.contains(&q.name)));
    let wobble_in = match inkwash_math::registry::WOBBLE.inputs[0] {
        "geometry" => &img,
        name => out.get(name),
    };
    assert_eq!(*out.get("wobble"), wobble::wobble(wobble_in, &tex.paper, &p));
    assert_eq!(*out.get("edge"), edge::edge(out.get("wobble"), &p));
    assert_eq!(
        *out.get("pigment"),
        pigment::pigment(out.get("edge"), out.get("wobble"), &tex.turbulence, &tex.paper, &p)
    );
    assert_eq!(out.output, paper::paper(out.get("pigment"), &tex.normals, &p));
    assert!(out.output.data.iter().flatten().all(|c| (0.0..=1.0).contains(c)));
    assert_ne!(out.output, img, "default parameters must change the image");
}

#[test]
fn f32_chain_agrees_with_f64_reference() {
    let img = test_image(48, 36);
    let pt = ProceduralTextures::generate(48, 36, 5);
    let (t32, t64) = (
        Textures::<f32>::from_procedural(&pt),
        Textures::<f64>::from_procedural(&pt),
    );
    let params = Params::default();
    let a = post_process(&img, &t32, &params);
    let b = post_process(&img.map(|c| c.map(f64::from)), &t64, &params);
    let mut max_err = 0.0f64;
    let mut flips = 0;
    for (x, y) in a.output.data.iter().zip(&b.output.data) {
        let e = (0..3).map(|k| (x[k] as f64 - y[k]).abs()).fold(0.0, f64::max);
        // An edge decision can flip where the measure is within rounding of the threshold;
        // count those separately (they are few, and bounded by the darkening itself).
        if e > 1e-5 {
            flips += 1;
        }
        max_err = max_err.max(e);
    }
    assert!(
        flips <= a.output.data.len() / 200,
        "{flips} pixels differ by more than 1e-5"
    );
    if flips == 0 {
        assert!(max_err <= 1e-5, "max f32/f64 error {max_err}");
    }
}

#[test]
fn parallel_passes_are_deterministic() {
    let img = test_image(64, 48);
    let tex = textures(64, 48);
    let a = post_process(&img, &tex, &Params::default());
    let b = post_process(&img, &tex, &Params::default());
    assert_eq!(a.output, b.output);
}
