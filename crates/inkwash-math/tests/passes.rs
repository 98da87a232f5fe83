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
            // The turbulence is read magnified 2× (pixel centre (x + ½)/2, texel centres at
            // i + ½): between texels ⌊x/2 − ¼⌋ and the next, weights ¾ and ¼ or ¼ and ¾.
            let taps = |i: u32, n: u32| {
                let u = f64::from(i) / 2.0 - 0.25;
                let i0 = u.floor();
                let at = |k: f64| (k as i64).rem_euclid(i64::from(n)) as u32;
                (at(i0), at(i0 + 1.0), u - i0)
            };
            let ((x0, x1, fx), (y0, y1, fy)) = (taps(x, 20), taps(y, 14));
            let row = |yy: u32| {
                let (a, b) = (tex.turbulence.get(x0, yy), tex.turbulence.get(x1, yy));
                a + (b - a) * fx
            };
            let t = row(y0) + (row(y1) - row(y0)) * fy;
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
        paper_color: [1.0; 3],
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
            geometry: None,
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

/// The edge measure at `(x, y)`, read as `edge::edge_pixel` reads it (clamp to edge).
fn measure<F: inkwash_math::Float>(img: &Image<[F; 3]>, x: u32, y: u32) -> F {
    let mut n = [[F::ZERO; 3]; 3];
    for dy in -1i32..=1 {
        for dx in -1i32..=1 {
            n[(dy + 1) as usize][(dx + 1) as usize] = intensity(img.load_clamped(x as i32 + dx, y as i32 + dy));
        }
    }
    edge::edge_measure(n)
}

/// A smooth image: gradients whose edge measure passes through the threshold in many
/// places, so that f32 and f64 decide some pixels differently.
fn smooth_image(w: u32, h: u32, k: u32) -> Image<[f32; 3]> {
    let f = 0.05 + 0.03 * k as f32;
    Image::from_fn(w, h, |x, y| {
        let (x, y) = (x as f32, y as f32);
        [
            0.5 + 0.5 * (f * x + 0.3 * y * f).sin(),
            0.5 + 0.5 * (f * y * 1.3).cos(),
            (0.02 * (x + y)).fract(),
        ]
    })
}

/// The default chain in f32 against the same chain in f64, on the two-tone test image and
/// on smooth gradients over 17 texture seeds.
///
/// Where no decision flips, the two agree to 1e-5. The decision of the default chain whose
/// inputs rounding moves is the edge pass's `edge_measure > edge_threshold`: the wobble's
/// bilinear sample is continuous across texel boundaries, and the pigment's and paper's
/// blank-paper tests see exact white in both types (a bilinear sample of equal taps is
/// exact), which the forced comparison below would catch otherwise. Where it flips:
/// - *where*: the f64 edge measure is within 1e-5 of the threshold: the f32 measure's own
///   rounding (nine additions of values ≤ 1 and a division, ≤ 6e-7) plus the f32 wobble's
///   error in its nine inputs (≤ 4e-6, the largest non-flip error measured here) is under
///   it; the flip measured (1 in 163,200 pixels) lies 5.9e-9 from the threshold;
/// - *how much*: the f64 chain with the f32 decision at those pixels agrees with the f32
///   chain to 1e-5 everywhere, so the whole difference is the darkening itself, at most
///   (d − 1)/4 per channel at the edge pass (eq. 3.1 moves C by C(1 − C)(d − 1)), which the
///   pigment and paper passes carry on; the measured largest is printed.
///
/// Two parameter sets: the defaults (which also bleed and granulate before the wobble; no
/// edge decision flips on these images over seeds 0..128), and the thesis's chain alone, the
/// first defaults (edge threshold 0.02, white paper), where one does.
#[test]
fn f32_chain_agrees_with_f64_reference() {
    let thesis = Params {
        bleeding: 0.0,
        granulation: 0.0,
        edge_threshold: 0.02,
        turbulence_beta: 0.6,
        dispersion_beta: 0.5,
        paper_strength: 0.5,
        paper_color: [1.0; 3],
        ..Params::default()
    };
    let mut s = ChainStats::default();
    for params in [Params::default(), thesis] {
        for (k, (w, h)) in [(48u32, 36u32), (64, 48)].into_iter().enumerate() {
            // Seed 106 holds the one flip of seeds 0..128 (1,228,800 pixels over both sets; the
            // thesis chain, 64×48), a search made when the paper grain became a fine tooth.
            for seed in (0..16u32).chain([106]) {
                let img = if k == 0 && seed < 4 {
                    test_image(w, h)
                } else {
                    smooth_image(w, h, seed % 8)
                };
                compare_chains(&img, seed, &params, &mut s);
            }
        }
        assert!(
            s.max_flip_err <= (f64::from(params.edge_density) - 1.0) / 4.0 + 1e-5,
            "{}",
            s.max_flip_err
        );
    }
    let ChainStats {
        flips,
        pixels,
        max_err,
        max_flip_err,
        max_gap,
    } = s;
    eprintln!(
        "{pixels} pixels: {flips} edge decisions flipped (largest distance of the f64 measure from the threshold {max_gap:.2e}); \
         elsewhere max error {max_err:.2e}; at the flips, max {max_flip_err:.4}"
    );
    // The smooth images are there to make decisions flip: a run without one tests nothing.
    assert!(flips > 0, "no decision flipped: the flip bounds went untested");
}

/// What [`compare_chains`] measured, summed over its calls.
#[derive(Default)]
struct ChainStats {
    flips: usize,
    pixels: usize,
    max_err: f64,
    max_flip_err: f64,
    max_gap: f64,
}

/// One image of [`f32_chain_agrees_with_f64_reference`]: the chain at `params` in f32 and in
/// f64 on the textures of `seed`, and the f64 chain with the f32 edge decisions forced.
fn compare_chains(img: &Image<[f32; 3]>, seed: u32, params: &Params, s: &mut ChainStats) {
    let (w, h) = (img.width, img.height);
    let (p32, p64) = (PostParams::<f32>::new(params), PostParams::<f64>::new(params));
    let pt = ProceduralTextures::generate(w, h, u64::from(seed));
    let (t32, t64) = (
        Textures::<f32>::from_procedural(&pt),
        Textures::<f64>::from_procedural(&pt),
    );
    let a = post_process(img, &t32, params);
    let b = post_process(&img.map(|c| c.map(f64::from)), &t64, params);
    let (wob32, wob64) = (a.get("wobble"), b.get("wobble"));
    // The f64 edge pass with the f32 chain's decisions (taken in f32, as it took them).
    let forced = Image::from_fn(w, h, |x, y| {
        let dark32 = measure(wob32, x, y) > p32.edge_threshold;
        let m64 = measure(wob64, x, y);
        if dark32 != (m64 > p64.edge_threshold) {
            let gap = (m64 - p64.edge_threshold).abs();
            s.max_gap = s.max_gap.max(gap);
            assert!(gap < 1e-5, "seed {seed} ({x}, {y}): a flip {gap:e} from the threshold");
            s.flips += 1;
        }
        let c = wob64.get(x, y);
        if dark32 {
            darken3(c, p64.edge_density)
        } else {
            c
        }
    });
    let pigmented = pigment::pigment(&forced, wob64, &t64.turbulence, &t64.paper, &p64);
    let forced_out = paper::paper(&pigmented, &t64.normals, &p64);
    let err = |x: &[f32; 3], y: &[f64; 3]| (0..3).map(|c| (f64::from(x[c]) - y[c]).abs()).fold(0.0, f64::max);
    for ((x, y), f) in a.output.data.iter().zip(&b.output.data).zip(&forced_out.data) {
        let e_forced = err(x, f);
        assert!(
            e_forced <= 1e-5,
            "seed {seed}: with the f32 decisions the chains differ by {e_forced:e}"
        );
        let e = err(x, y);
        if e > 1e-5 {
            s.max_flip_err = s.max_flip_err.max(e);
        } else {
            s.max_err = s.max_err.max(e);
        }
        s.pixels += 1;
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
