//! What a failing case reports: the texels outside the acceptance ([`Texel`]) and the table
//! of them ([`Mismatch::render`]).

use std::fmt::Write as _;

use inkwash_gpu::IntermediateFormat;

use super::oracle::C3;
use super::value;

/// One failing texel, for the table.
#[derive(Clone, Debug)]
pub struct Texel {
    /// Position.
    pub x: u32,
    /// Position.
    pub y: u32,
    /// The input at this texel (the colour; for geometry, the GPU's normal).
    pub input: [f32; 3],
    /// The f32 CPU mirror.
    pub e32: [f32; 3],
    /// The f64 CPU mirror.
    pub e64: [f64; 3],
    /// The oracle's candidate boxes.
    pub cands: Vec<String>,
    /// The GPU's value.
    pub gpu: [f32; 3],
    /// The error against the f32 mirror, in the format's unit.
    pub err: String,
}

fn err_units(e: f32, g: f32, format: IntermediateFormat) -> (f64, &'static str) {
    let (e, g) = (f64::from(e), f64::from(g));
    let d = g - e;
    match format {
        IntermediateFormat::Rgba32Float => (d / value::ulp32(e.abs().max(f64::from(f32::MIN_POSITIVE))), "ULP"),
        IntermediateFormat::Rgba16Float => {
            let a = e.abs().max(2f64.powi(-14));
            (d / 2f64.powi(a.log2().floor() as i32 - 10), "f16 ULP")
        }
        IntermediateFormat::Rgba8Unorm => (d * 255.0, "LSB"),
    }
}

impl Texel {
    /// A row of the table.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        x: u32,
        y: u32,
        input: [f32; 3],
        e32: [f32; 3],
        e64: [f64; 3],
        cands: &[C3],
        gpu: [f32; 3],
        format: IntermediateFormat,
    ) -> Texel {
        let mut worst: Option<(f64, &str)> = None;
        let mut nan = false;
        for k in 0..3 {
            if e32[k].is_nan() != gpu[k].is_nan() {
                nan = true;
                continue;
            }
            if e32[k].is_nan() || (e32[k] == gpu[k]) {
                continue;
            }
            let (d, unit) = err_units(e32[k], gpu[k], format);
            if worst.is_none_or(|(w, _)| d.abs() > w.abs()) {
                worst = Some((d, unit));
            }
        }
        let err = match (worst, nan) {
            (_, true) => "NaN vs number".to_string(),
            (Some((d, unit)), _) => format!("{d:+.1} {unit}"),
            (None, _) => "0".to_string(),
        };
        Texel {
            x,
            y,
            input,
            e32,
            e64,
            cands: cands
                .iter()
                .map(|c| format!("({}, {}, {})", c[0], c[1], c[2]))
                .collect(),
            gpu,
            err,
        }
    }
}

/// What one case found wrong.
#[derive(Clone, Debug, Default)]
pub struct Mismatch {
    /// Texels the GPU got outside the acceptance.
    pub texels: Vec<Texel>,
    /// Texels where the oracle rejects the f32 mirror itself: a bug of the oracle.
    pub oracle: Vec<Texel>,
    /// Texels where the oracle rejects the f64 mirror (rounded to f32): a bug of the oracle
    /// too, since the f64 evaluation is as conforming as the f32 one.
    pub oracle64: Vec<Texel>,
    /// Other findings (one line each).
    pub extra: Vec<String>,
    /// The case could not run (boxed: the rare case keeps `Result<_, Mismatch>` small).
    pub error: Option<Box<str>>,
    /// Texels compared.
    pub total: usize,
}

impl Mismatch {
    /// Notes texel (x, y) of `what` when its `alpha` is not exactly 1 (up to 8 findings):
    /// every pass and every geometry entry writes an opaque pixel, and a user pass or a
    /// readback (`PassBuffer::to_rgba8`) may read its alpha.
    pub fn require_opaque(&mut self, x: u32, y: u32, what: &dyn std::fmt::Display, alpha: f32) {
        if alpha.to_bits() != 1f32.to_bits() && self.extra.len() < 8 {
            self.extra.push(format!(
                "({x}, {y}): {what} alpha = {alpha:?} (an opaque pixel has exactly 1)"
            ));
        }
    }

    /// A case that could not run.
    pub fn error(msg: String) -> Mismatch {
        Mismatch {
            error: Some(msg.into_boxed_str()),
            ..Mismatch::default()
        }
    }

    /// Nothing found.
    pub fn is_empty(&self) -> bool {
        self.texels.is_empty()
            && self.oracle.is_empty()
            && self.oracle64.is_empty()
            && self.extra.is_empty()
            && self.error.is_none()
    }

    /// The table of failing texels (at most 12 rows each).
    pub fn render(&self) -> String {
        let total = self.total;
        let mut s = String::new();
        if let Some(e) = &self.error {
            let _ = writeln!(s, "error: {e}");
        }
        let fmt3 = |c: [f32; 3]| format!("[{:?}, {:?}, {:?}]", c[0], c[1], c[2]);
        let table = |s: &mut String, rows: &[Texel]| {
            let _ = writeln!(
                s,
                "  {:<10} {:<40} {:<40} {:<40} error",
                "texel", "input", "expected (f32 mirror)", "actual (GPU)"
            );
            for t in rows.iter().take(12) {
                let _ = writeln!(
                    s,
                    "  {:<10} {:<40} {:<40} {:<40} {}",
                    format!("({}, {})", t.x, t.y),
                    fmt3(t.input),
                    fmt3(t.e32),
                    fmt3(t.gpu),
                    t.err
                );
                let _ = writeln!(
                    s,
                    "  {:<10} f64 mirror [{:.9}, {:.9}, {:.9}]; accepted: {}",
                    "",
                    t.e64[0],
                    t.e64[1],
                    t.e64[2],
                    if t.cands.is_empty() {
                        "—".to_string()
                    } else {
                        t.cands.join(" or ")
                    }
                );
            }
            if rows.len() > 12 {
                let _ = writeln!(s, "  … and {} more", rows.len() - 12);
            }
        };
        if !self.texels.is_empty() {
            let _ = writeln!(
                s,
                "{} of {total} texels outside the acceptance (GPU vs CPU mirror, see xtask/src/prop/oracle.rs):",
                self.texels.len()
            );
            table(&mut s, &self.texels);
        }
        if !self.oracle.is_empty() {
            let _ = writeln!(
                s,
                "ORACLE BUG: at {} texels the oracle rejects the f32 CPU mirror itself (xtask/src/prop/oracle.rs is wrong, not the shader):",
                self.oracle.len()
            );
            table(&mut s, &self.oracle);
        }
        if !self.oracle64.is_empty() {
            let _ = writeln!(
                s,
                "ORACLE BUG: at {} texels the oracle rejects the f64 CPU mirror (rounded to f32; xtask/src/prop/oracle.rs is wrong, not the shader):",
                self.oracle64.len()
            );
            table(&mut s, &self.oracle64);
        }
        for e in &self.extra {
            let _ = writeln!(s, "{e}");
        }
        s
    }
}
