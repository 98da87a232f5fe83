//! The known survivors ([`EQUIVALENT`]), each with the reason: the equivalent mutants, which
//! no observable output can tell from the original (proven by the argument written next to
//! each), and the known survivors that are *not* equivalent (device-dependent, or equal only
//! within rounding), which count as survivors in the score.

use super::Mutant;

/// A survivor known to be an equivalent mutant: no output of the pipeline can change.
/// Matched by file, enclosing function, a span of the trimmed source line that covers the
/// mutated text, the original and the replacement (not by line number, so it survives edits
/// elsewhere in the file).
pub struct Equivalent {
    /// The file.
    pub file: &'static str,
    /// The enclosing function (empty = any).
    pub function: &'static str,
    /// A substring of the trimmed source line that contains the mutated text (empty = any).
    pub at: &'static str,
    /// The original text (empty = any).
    pub original: &'static str,
    /// The replacement (empty = any).
    pub replacement: &'static str,
    /// Why it is equivalent, or why it survives.
    pub why: &'static str,
    /// Whether it is proven equivalent (excluded from the score) or only a survivor whose
    /// reason is known (it counts against the score).
    pub kind: Kind,
}

/// What a known survivor is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// No output can change, by the written argument: left out of the score.
    Equivalent,
    /// Not provably equivalent: reachable on another device (`REPEAT_FIX`), or different
    /// within rounding (`MIRRORED`). Explained, but a survivor.
    Survivor,
}

const fn eq(
    file: &'static str,
    function: &'static str,
    at: &'static str,
    original: &'static str,
    replacement: &'static str,
    why: &'static str,
) -> Equivalent {
    Equivalent {
        file,
        function,
        at,
        original,
        replacement,
        why,
        kind: Kind::Equivalent,
    }
}

impl Equivalent {
    /// The same entry as a known survivor that is not equivalent (see [`Kind::Survivor`]).
    const fn survivor(self) -> Equivalent {
        Equivalent {
            kind: Kind::Survivor,
            ..self
        }
    }
}

const HOST_CLAMPED: &str = "the parameter is already clamped to ±PARAM_LIMIT (NaN replaced) on the host by PostParams::new, whose values are uploaded as they are";
const INTENSITIES: &str = "every caller passes intensities, already in [0, 1] (intensity() clamps with clamp01_3; fs_after_wobble decodes them bit-exactly)";
const MIRRORED: &str = "mirrors the 3×3 neighbourhood: the edge measure is symmetric, the same differences summed in another order (equal within rounding)";
const LOOP_START: &str = "an extra first iteration at −2: wgpu's Restrict bounds checks keep its store inside the array, a later iteration overwrites it, its texture read is clamp-addressed";
const LOOP_END: &str = "an extra last iteration at k = 2 over a vec2: wgpu's Restrict bounds checks read q[1] and store into i[1], which then gets the value it already holds";
const EDGE_GUARD: &str = "(enabled & ENABLE_EDGE) is 0 or 2, so `!= 1u` is always true: the neighbourhood is also loaded when edge darkening is off, and then nothing reads it";
const DISK_ORDER: &str = "the disk dx² + dy² ≤ r² is symmetric, so the loop reads the same texels in another order; `found` is an OR and `darkest` a channel minimum from 1 (min_ never takes a NaN), both independent of the order: exactly equal, not within rounding";
const SUB_PIXEL: &str = "for k in [0, 0.001) the radius ⌊min(|k|, 8)⌋ is 0 and no neighbour is read (the centre is never a seam of itself), so whether such a k counts as gaps never shows";
const DISK_SUM_ORDER: &str = "the disk is symmetric and the weight depends on d² only, so the mirrored read sums the same weighted texels in another order: equal within the rounding of the sums, which the oracle admits (not equal)";
const DISK_MINMAX_ORDER: &str = "the disk dx² + dy² ≤ r² is symmetric, so the mirrored loop reads the same texels in another order; a channel minimum or maximum of values that abstraction_of has made finite and normal (or 0) is independent of the order: exactly equal, not within rounding";
const TAP_SUM_ORDER: &str = "the taps −R … R are symmetric and the weight and the reach depend on |a| only, so the mirrored read sums the same increments in another order: equal within the rounding of the sums, which the oracle admits (not equal)";
const KQ_POSITIVE: &str = "in this branch the pixel is behind the tap by more than 0.0002, so the tap's depth is below 1 (depths are clamped to [0, 1]): it is covered, its horizontal control is 1 and its vertical one, the horizontal's blurred control, at least w(0)/W ≥ 0.039 (R ≤ 24); so kq > 0, kq ≥ 0 and kq > 0.001 agree";
const LOOP_END3: &str = "an extra last iteration at k = 3 over vec3s: wgpu's Restrict bounds checks read p[2] and store into i[2] and f[2], which then get the values they already hold";
const FMAIN_OBJECT: &str = "fs_main_object draws only on a device whose colour-attachment bytes per sample fit the colour, the two G-buffer targets and the object target (at least 52 bytes); lavapipe allows fewer, so there its frames draw fs_object and no check reaches it (prop geometry checks it, as fs_color and fs_object, on a device that draws it): device-dependent";
const NOISE_CLAMP: &str = "the grey's only reader is density() (pigment_object_pixel), which clamps it to [0, 1] again (select(clamp01(i), 0.5, is_nan(i))), and the sum is never NaN (lattice values in [0, 1), fade weights of q − ⌊q⌋ for q clamped to ±COORD_LIMIT), so dropping this clamp01 changes nothing that is read, though 2 to 6% of points fall outside [0, 1] before it. density()'s own clamp is the other half of the pair: each is equivalent while the other stands";
const REPEAT_FIX: &str = "repeat_texel's second reduction and correction selects are reached only with an inexact f32 quotient (Vulkan allows 2.5 ULP); with correctly rounded division (lavapipe) r0 is already in [0, n). The CPU twin replays perturbed quotients (unit test repeat_texel_without_division_is_exact)";

/// The known equivalent mutants (reviewed by hand; see the mutation section of the README).
pub const EQUIVALENT: &[Equivalent] = &[
    eq("common.wgsl", "darken", "clamp_param(d, 1.0)", "1.0", "",
        "d is the host-clamped edge_density or a density() (finite, |d| ≤ ½·10³⁰ + 1): clamp_param's NaN value is never used"),
    eq("common.wgsl", "density", "clamp_param(beta, 0.0)", "", "", HOST_CLAMPED),
    eq("common.wgsl", "density", "select(clamp01(i), 0.5, is_nan(i))", "0.5", "",
        "the NaN branch is never taken: every caller passes a grey that is not NaN, a bilinear sample of the Rgba8Unorm turbulence or paper (pigment.lib.wgsl's pigment_pixel; a lerp of finite values in [0, 1]) or the object-space noise, which ends in clamp01 (turbulence_noise, dispersion_noise), whose max_ maps NaN to 0"),
    eq("common.wgsl", "density", "select(clamp01(i), 0.5, is_nan(i))", "clamp01(i)", "(i)",
        "every caller passes a grey already in [0, 1]: a bilinear sample of the Rgba8Unorm turbulence or paper, a lerp of values in [0, 1], which correctly rounded arithmetic keeps in [0, 1] (as wobble_offset's clamp01(paper)), or the object-space noise, which ends in clamp01"),
    eq("wobble.lib.wgsl", "wobble_offset", "clamp_param(d, 0.0)", "clamp_param(d, 0.0)", "", HOST_CLAMPED),
    eq("wobble.lib.wgsl", "wobble_offset", "clamp_param(d, 0.0)", "0.0", "", HOST_CLAMPED),
    eq("paper.lib.wgsl", "paper_light", "clamp_param(s, 0.0)", "", "", HOST_CLAMPED),
    eq("wobble.lib.wgsl", "wobble_offset", "clamp01(paper)", "clamp01(paper)", "",
        "its only caller passes a bilinear sample of the Rgba8Unorm paper, a lerp of values in [0, 1], which correctly rounded arithmetic keeps in [0, 1]"),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[1][1])", "clamp01(n[1][1])", "", INTENSITIES),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[0][1])", "clamp01(n[0][1])", "", INTENSITIES),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[1][0])", "clamp01(n[1][0])", "", INTENSITIES),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[1][2])", "clamp01(n[1][2])", "", INTENSITIES),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[2][1])", "clamp01(n[2][1])", "", INTENSITIES),
    eq("edge.lib.wgsl", "edge_measure", "clamp01(n[row][col])", "clamp01(n[row][col])", "", INTENSITIES),
    eq("common.wgsl", "bilinear_clamp", "vec2<f32>(-1.0, -1.0)", "1.0", "",
        "lower bound −1 → −1.001: for p in [−1.001, −1) both taps clamp to texel 0 and lerp(t, t, f) is t (NaN for a non-finite t), as at p = −1"),
    eq("common.wgsl", "repeat_texel", "i - i32", "-", "+",
        "the first reduction's sign flipped gives r0 = i + ⌊i/n⌋·n, |r0| ≤ 2|i| ≤ 2²⁴ + 4, which the second reduction and the selects still bring into [0, n) when the division is correctly rounded (lavapipe; prop helpers' table shows it): a device with Vulkan's 2.5-ULP division may not").survivor(),
    eq("common.wgsl", "encode_f32_unorm8", "+ 0.25", "0.25", "",
        "any offset in [2⁻¹⁰, 0.5 − 2⁻¹⁰] stores the byte itself under a conversion rounding to nearest or toward zero, so the texture holds the same bytes: prop helpers checks exactly that contract for every byte of every lane, and the mutated offset passes it"),
    eq("common.wgsl", "decode_f32_unorm8", "t * 255.0", "255.0", "",
        "the loaded texel is byte/255, and round(byte·(1 + δ)) = byte for every byte 0…255 while 255·δ < 0.5 (δ = 0.001 here gives at most 0.255): the same bits, for all 256 bytes of every lane in prop helpers' carrier table"),
    eq("common.wgsl", "vs_fullscreen", "* 4 - 1", "4", "5",
        "the larger triangle (−1 … 4) still covers the whole viewport, and every fragment reads only @builtin(position), the pixel centre, whatever the triangle: no varying is interpolated"),
    eq("common.wgsl", "vs_fullscreen", "vec4<f32>(x, y, 0.0, 1.0)", "0.0", "0.001",
        "z = 0.001 is inside the clip volume (0 ≤ z ≤ w), and no pipeline that draws vs_fullscreen has a depth attachment or reads the fragment depth"),
    eq("copy.wgsl", "fs_output", "clamp01_3(c)", "clamp01_3(c)", "",
        "the clamp matters only for values outside [0, 1] or NaN: the built-in passes write values in [0, 1] (prop checks each), the Rgba8Unorm attachment saturates the rest, and only a user pass's NaN reaches it, whose unorm conversion is the device's"
    ).survivor(),
    eq("common.wgsl", "repeat_texel", "r0 - i32", "-", "+", REPEAT_FIX).survivor(),
    eq("common.wgsl", "repeat_texel", "(f32(r0) / f32(m))) * m", "*", "/", REPEAT_FIX).survivor(),
    eq("common.wgsl", "repeat_texel", "select(r1, r1 + m, r1 < 0)", "", "", REPEAT_FIX).survivor(),
    eq("common.wgsl", "repeat_texel", "r2 - m", "-", "+", REPEAT_FIX).survivor(),
    eq("common.wgsl", "repeat_texel", "r2 >= m", ">=", ">", REPEAT_FIX).survivor(),
    eq("edge.lib.wgsl", "edge_pixel", "i32(pix.x) + dx", "+", "-", MIRRORED).survivor(),
    eq("edge.lib.wgsl", "edge_pixel", "i32(pix.y) + dy", "+", "-", MIRRORED).survivor(),
    eq("edge.lib.wgsl", "edge_pixel", "var dy = -1", "1", "2", LOOP_START),
    eq("edge.lib.wgsl", "edge_pixel", "var dx = -1", "1", "2", LOOP_START),
    eq("fused.lib.wgsl", "finish_output", "vec4<f32>(clamp01_3(c), 1.0)", "1.0", "",
        "DIRECT_OUTPUT pipelines render only into the Rgba8Unorm output, which stores 1.001 as 1"),
    eq("copy.wgsl", "fs_output", "vec4<f32>(clamp01_3(c), 1.0)", "1.0", "",
        "fs_output renders only into the Rgba8Unorm output, which stores 1.001 as 1"),
    eq("wobble.wgsl", "fs_with_intensity", "vec4<f32>(w, 1.0)", "1.0", "",
        "the split kernel's internal wobbled image: fs_after_wobble reads only its rgb"),
    eq("fused.wgsl", "", "(params.enabled & ENABLE_EDGE) != 0u", "0u", "1u", EDGE_GUARD),
    eq("fused_compute.wgsl", "", "(params.enabled & ENABLE_EDGE) != 0u", "0u", "1u", EDGE_GUARD),
    eq("fused.wgsl", "", "i32(pix.x) + dx", "+", "-", MIRRORED).survivor(),
    eq("fused.wgsl", "", "i32(pix.y) + dy", "+", "-", MIRRORED).survivor(),
    eq("fused.wgsl", "", "var dy = -1", "1", "2", LOOP_START),
    eq("fused.wgsl", "", "var dx = -1", "1", "2", LOOP_START),
    eq("abstraction.wgsl", "", "ABSTRACTION_MAX_RADIUS: f32 = 8.0", "8.0", "",
        "the radius is ⌊min(max(K, 0), 8)⌋: for K in [8, 8.008) the mutant's ⌊K⌋ is 8 too, and at or above 8.008 it is 8 again"),
    eq("abstraction.wgsl", "abstraction_radius", "max_(0.0, k)", "0.0", "",
        "max_(0.001, K) differs from max_(0, K) only for K < 0.001 (and NaN, which the host already made 0), whose floor is 0 either way"),
    eq("abstraction.wgsl", "disk_pixel", "i32(pix.x) + dx", "+", "-", DISK_MINMAX_ORDER),
    eq("abstraction.wgsl", "disk_pixel", "i32(pix.y) + dy", "+", "-", DISK_MINMAX_ORDER),
    eq("abstraction.wgsl", "fs_dilate", "", "1.0", "",
        "fs_dilate is the second and third of the pass's four draws (Pass::steps): it draws only into the scratch images between them, whose alpha no draw reads (disk_pixel reads .rgb); the last draw, fs_erode, writes the pass's output and its alpha"),
    eq("gaps_overlaps.wgsl", "", "GAPS_OVERLAPS_MAX_RADIUS: f32 = 8.0", "8.0", "",
        "the radius is ⌊min(|K|, 8)⌋: for |K| in [8, 8.008) the mutant's ⌊|K|⌋ is 8 too, and at or above 8.008 it is 8 again"),
    eq("gaps_overlaps.wgsl", "gaps_overlaps_radius", "max_(0.0, abs(k))", "0.0", "",
        "max_(0.001, |k|) differs from max_(0, |k|) only for |k| < 0.001 (and NaN), whose floor is 0 either way"),
    eq("gaps_overlaps.wgsl", "gaps_overlaps_pixel", "k < 0.0", "<", "<=", SUB_PIXEL),
    eq("gaps_overlaps.wgsl", "gaps_overlaps_pixel", "k < 0.0", "0.0", "", SUB_PIXEL),
    eq("gaps_overlaps.wgsl", "gaps_overlaps_pixel", "i32(pix.x) + dx", "+", "-", DISK_ORDER),
    eq("gaps_overlaps.wgsl", "gaps_overlaps_pixel", "i32(pix.y) + dy", "+", "-", DISK_ORDER),
    eq("ink_diffusion.wgsl", "ink_diffusion_pixel", "i32(pix.y) + dy", "+", "-", DISK_SUM_ORDER).survivor(),
    eq("bleeding.wgsl", "bleeding_control", "return 1.0", "1.0", "",
        "the control is read only through bleeding_of (bleeding_texel), whose clamp to [0, 1] makes 1.001 exactly 1"),
    eq("bleeding.wgsl", "bleeding_bleeds", "return kq > 0.0", ">", ">=", KQ_POSITIVE),
    eq("bleeding.wgsl", "bleeding_bleeds", "return kq > 0.0", "0.0", "", KQ_POSITIVE),
    eq("bleeding.wgsl", "bleeding_bleeds", "return ks > 0.0", "0.0", "",
        "ks > 0.001 differs from ks > 0 only for a vertical control in (0, 0.001]: a paper pixel that the horizontal draw reached by its farthest taps alone (w(R)/W < 0.001 needs R ≥ 14), whose bleeding is then blended with weight 5·α < 0.005 into a tint of at most α: a change below the rounding the oracle admits").survivor(),
    eq("bleeding.wgsl", "depth_at", "clamp01_flushed(t.r + t.g)", "+", "-",
        "the depth copy's low part g is 0 in the r32float copy that Vulkan (and prop's upload) makes, so r − g is r there; only GL's split copy (the geometry's fs_depth_split draw) has a g, and neither prop nor the goldens run on GL (the CLI's GL test does)").survivor(),
    eq("bleeding.wgsl", "bleeding_pixel", "let qx = x + a * d.x", "+", "-", TAP_SUM_ORDER).survivor(),
    eq("bleeding.wgsl", "bleeding_pixel", "let qy = y + a * d.y", "+", "-", TAP_SUM_ORDER).survivor(),
    eq("dry_brush.wgsl", "flying_white_across", "len2 <= FLYING_WHITE_MIN_TILT", "<=", "<",
        "the two differ only where len2 is exactly the f32 constant 1e-6: no f32 component squares to it (the squares near it skip it), so it takes two nonzero components, whose sum a GPU may contract into an FMA and round otherwise; no deterministic case reaches it").survivor(),
    eq("common.wgsl", "bilinear_setup", "k < 2", "<", "<=", LOOP_END),
    eq("common.wgsl", "bilinear_setup", "k < 2", "2", "3", LOOP_END),
    eq("geometry.wgsl", "sample_paint", "k < 2", "<", "<=", LOOP_END),
    eq("geometry.wgsl", "sample_paint", "k < 2", "2", "3", LOOP_END),
    eq("depth.wgsl", "fs_depth", "0.0, 0.0, 1.0", "", "",
        "the depth copy's target is r32float: only the red channel is stored; green, blue and alpha are discarded"),
    eq("geometry.wgsl", "", "STYLE_WATERCOLOUR: u32 = 0u", "0u", "",
        "STYLE_WATERCOLOUR is read by no expression: shade tests geo.style == STYLE_INK and cel-shades every other value, so the constant never reaches the compiled code (it names the value the host writes for watercolour)"),
    eq("geometry.wgsl", "", "WRAP_CLAMP: u32 = 2u", "2u", "",
        "WRAP_CLAMP is read by no expression: wrap_texel tests WRAP_REPEAT and WRAP_MIRROR and clamps every other value, so the constant never reaches the compiled code (it names the value the host writes for Wrap::Clamp)"),
    eq("geometry.wgsl", "ink", "silhouette_width > eps", ">", ">=",
        "`>` and `>=` differ only at silhouette_width = eps, where select(eps, silhouette_width, …) is eps either way: the same value"),
    eq("geometry.wgsl", "ink", "clamp01_3(lerp3(clamp01_3(ink_color), vec3<f32>(1.0, 1.0, 1.0), tone))",
        "clamp01_3(lerp3(clamp01_3(ink_color), vec3<f32>(1.0, 1.0, 1.0), tone))", "",
        "the lerp's operands are in [0, 1] and never NaN: clamp01_3(ink_color), white, and tone = interior·rim, where interior = lerp(1 − clamp01(darkness), 1, clamp01(n·l)) and rim = t²(3 − 2t) for t = clamp01(|n·v|/width) (width ≥ 1e-6). A lerp a + (b − a)·t of a, b, t in [0, 1] stays in [0, 1] under correctly rounded arithmetic, fused or not: b − a ≥ −a rounds to at least −a, so the sum is at least 0; (b − a)·t is at most fl(1 − a) = 1 − a + δ with δ ≤ 2⁻²⁵, so the sum is at most 1 + 2⁻²⁵, which rounds to 1. The rim stays in [0, 1] for every f32 t in [0, 1] (a product, nothing to contract; inkwash-math's test ink_rim_stays_in_the_unit_interval_for_every_f32 checks all of them), and so does the product tone. So the outer clamp01_3 never changes a value"),
    eq("geometry.wgsl", "fs_main_object", "", "1.0", "1.001", FMAIN_OBJECT).survivor(),
    eq("pigment.wgsl", "turbulence_noise", "clamp01(0.5 + NOISE_GAIN * sum)", "clamp01(0.5 + NOISE_GAIN * sum)", "", NOISE_CLAMP),
    eq("pigment.wgsl", "dispersion_noise", "clamp01(0.5 + NOISE_GAIN * sum)", "clamp01(0.5 + NOISE_GAIN * sum)", "", NOISE_CLAMP),
    eq("pigment.wgsl", "value_noise3", "k < 3", "<", "<=", LOOP_END3),
    eq("pigment.wgsl", "value_noise3", "k < 3", "3", "4", LOOP_END3),
    eq("fused.lib.wgsl", "finish_output", "vec4<f32>(clamp01_3(c), 1.0)", "clamp01_3(c)", "",
        "as fs_output's clamp: it matters only for values outside [0, 1] or NaN, which the Rgba8Unorm target of a DIRECT_OUTPUT pipeline saturates, except a NaN (a wobble of a NaN input with the rest of the chain off), whose unorm conversion is the device's (lavapipe's gives 0, as clamp01_3)").survivor(),
    eq("pigment.wgsl", "value_noise3", "select(min_(max_(p[k], -COORD_LIMIT), COORD_LIMIT), 0.0, is_nan(p[k]))", "0.0", "0.001",
        "a NaN coordinate (only a NaN object position, which prop generates and real geometry does not) read as 0.001 rather than 0 moves the fade weight from 0 to 3·10⁻⁶, the noise by as much and the grey by at most 6·10⁻⁶: within the noise's slack in the oracle unless β is near 10⁵ (equal within rounding, not equal)").survivor(),
    eq("geometry.wgsl", "ink", "let eps = 1e-6", "", "",
        "the floor of the silhouette width: with a width at or below it, 1.001·10⁻⁶ and 10⁻⁶ give different tones only where |n·v| < 1.001·10⁻⁶, fragments exactly at the silhouette that no random case reaches (not equivalent)").survivor(),
    eq("fused_compute.wgsl", "cs_main", "pix.x < region.end.x && pix.y < region.end.y", "<", "<=",
        "stores one more column (row) past the region, from the invocations of its last blocks: inside the image that pixel lies past the painted region's reach, where the kernel computes what the outside already holds (white, or the blank paper, which the output takes), so a frame is unchanged; at the image's edge (every full-frame run, prop's included) the store is out of bounds, which WGSL lets a device drop (lavapipe does) or redirect to some texel of the image: device-dependent").survivor(),
    eq("pigment.wgsl", "value_noise3", "i + vec3<i32>(0, 0, 0)", "+", "-",
        "i − (0, 0, 0) is i: the same lattice point"),
    eq("ink_diffusion.wgsl", "ink_diffusion_amount", "max_(0.0, r)", "0.0", "",
        "max_(0.001, R) differs from max_(0, R) only for R < 0.001 (and NaN, which the host already made 0), where the radius ⌊·⌋ is 0 either way and ink_diffusion_pixel returns its input before the amount is read"),
];

fn covers(line: &str, at: &str, offset: usize, len: usize) -> bool {
    if at.is_empty() {
        return true;
    }
    line.match_indices(at)
        .any(|(p, _)| p <= offset && offset + len <= p + at.len())
}

/// Why `m` is a known equivalent mutant (its [`EQUIVALENT`] entry of [`Kind::Equivalent`]),
/// if it is one.
pub fn equivalence(m: &Mutant) -> Option<&'static str> {
    known_survivor(m).filter(|e| e.kind == Kind::Equivalent).map(|e| e.why)
}

/// The [`EQUIVALENT`] entry that explains `m`, equivalent or only known, if any.
pub fn known_survivor(m: &Mutant) -> Option<&'static Equivalent> {
    EQUIVALENT.iter().find(|e| {
        e.file == m.file
            && (e.function.is_empty() || e.function == m.function)
            && covers(&m.source_line, e.at, m.line_offset, m.original.len())
            && (e.original.is_empty() || e.original == m.original)
            && (e.replacement.is_empty() || e.replacement == m.replacement)
    })
}
