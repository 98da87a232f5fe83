//! `cargo xtask mutate [--budget N]`: do the tests catch shader bugs?
//!
//! Every mutant is one small edit of one `shaders/*.wgsl` file:
//!
//! | operator | edit |
//! |---|---|
//! | `arith` | a binary `+ − * /` flipped (`+`↔`−`, `*`↔`/`) |
//! | `compare` | a comparison flipped (`<`↔`>`, `<=`↔`>=`, `==`↔`!=`) |
//! | `boundary` | `>`↔`>=`, `<`↔`<=` |
//! | `literal` | a number nudged: a float ×1.001 (0 → 0.001), an integer + 1 |
//! | `clamp` | a clamp dropped: `clamp(x, lo, hi)`, `clamp01(x)`, `clamp01_3(x)`, `clamp_param(x, v)`, `min_/max_/min/max(x, y)` → `(x)` |
//!
//! Comments, attributes (`@binding(0)`, `@workgroup_size(8, 8)`) and the insides of type
//! brackets (`array<f32, 36>`) are not mutated.
//!
//! Each mutant is written into a copy of `shaders/` in a temporary directory — never into
//! the tree, so an interrupted run cannot leave it mutated — and judged in order:
//!
//! 1. naga validation of the copy ([`crate::validate::naga_problems`]): a mutant that does
//!    not validate, or that wgpu rejects when the renderer compiles it, is *killed by
//!    validate* (counted separately: it never reaches a test);
//! 2. the prop suite ([`crate::prop`], rgba32float, `--cases` per pass, the passes whose
//!    shaders include the mutated file), on a renderer made with
//!    `GpuRenderer::with_shader_dir(copy)`: a failure *kills*;
//! 3. the GPU golden cases ([`crate::golden::run_with`] with
//!    [`crate::golden::Engines::with_shader_dir`]): a failure kills;
//! 4. otherwise the mutant *survives*. Survivors known to be equivalent (no observable
//!    output can change) are listed with the reason in [`EQUIVALENT`]; any other survivor
//!    is a missing test.
//!
//! The score is `killed / (mutants − equivalent)`, with the raw `killed / mutants` next to it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

/// The kind of edit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operator {
    /// `+`↔`−`, `*`↔`/`.
    Arith,
    /// `<`↔`>`, `<=`↔`>=`, `==`↔`!=`.
    Compare,
    /// `>`↔`>=`, `<`↔`<=`.
    Boundary,
    /// A number nudged.
    Literal,
    /// A clamp dropped.
    Clamp,
}

impl Operator {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Operator::Arith => "arith",
            Operator::Compare => "compare",
            Operator::Boundary => "boundary",
            Operator::Literal => "literal",
            Operator::Clamp => "clamp",
        }
    }
}

/// One mutant: replace `original` at `start..end` of `file` by `replacement`.
#[derive(Clone, Debug)]
pub struct Mutant {
    /// The file, e.g. `common.wgsl`.
    pub file: String,
    /// Byte range in the file.
    pub start: usize,
    /// End of the range (exclusive).
    pub end: usize,
    /// The text replaced.
    pub original: String,
    /// The new text.
    pub replacement: String,
    /// The edit's kind.
    pub op: Operator,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The enclosing function (or `<global>`).
    pub function: String,
    /// The source line, trimmed.
    pub source_line: String,
    /// Byte offset of the mutated text in `source_line`.
    pub line_offset: usize,
}

impl Mutant {
    /// `common.wgsl:112:23 (darken) literal 1.0 → 1.001`.
    pub fn describe(&self) -> String {
        format!(
            "{}:{}:{} ({}) {} `{}` → `{}`",
            self.file,
            self.line,
            self.column,
            self.function,
            self.op.name(),
            self.original,
            self.replacement
        )
    }

    /// The mutated text of the file.
    pub fn apply(&self, src: &str) -> String {
        format!("{}{}{}", &src[..self.start], self.replacement, &src[self.end..])
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Num(String),
    Punct(String),
}

/// Tokens of WGSL with their byte offsets; comments skipped.
fn tokens(src: &str) -> Vec<(usize, usize, Tok)> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let mut depth = 0;
            while i < b.len() {
                if b[i..].starts_with(b"/*") {
                    depth += 1;
                    i += 2;
                } else if b[i..].starts_with(b"*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push((s, i, Tok::Ident(src[s..i].to_string())));
        } else if c.is_ascii_digit() || (c == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit()) {
            let s = i;
            if b[i..].starts_with(b"0x") || b[i..].starts_with(b"0X") {
                i += 2;
                while i < b.len() && (b[i].is_ascii_hexdigit()) {
                    i += 1;
                }
            } else {
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                    i += 1;
                }
                if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                    i += 1;
                    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                        i += 1;
                    }
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            while i < b.len() && matches!(b[i], b'u' | b'i' | b'f' | b'h') {
                i += 1;
            }
            out.push((s, i, Tok::Num(src[s..i].to_string())));
        } else {
            let two = if i + 1 < b.len() { &src[i..i + 2] } else { "" };
            let len = if [
                "<=", ">=", "==", "!=", "&&", "||", "->", "++", "--", "<<", ">>", "+=", "-=", "*=", "/=",
            ]
            .contains(&two)
            {
                2
            } else {
                src[i..].chars().next().map_or(1, char::len_utf8)
            };
            out.push((i, i + len, Tok::Punct(src[i..i + len].to_string())));
            i += len;
        }
    }
    out
}

/// Type constructors whose `<…>` are type brackets, not comparisons.
const GENERIC: &[&str] = &[
    "vec2",
    "vec3",
    "vec4",
    "mat2x2",
    "mat3x3",
    "mat4x4",
    "array",
    "texture_2d",
    "texture_storage_2d",
    "ptr",
    "atomic",
    "var",
    "bitcast",
];

/// Functions whose call "drops a clamp" when replaced by its first argument.
const CLAMPS: &[&str] = &[
    "clamp",
    "clamp01",
    "clamp01_3",
    "clamp_param",
    "min_",
    "max_",
    "min",
    "max",
];

fn line_col(src: &str, at: usize) -> (usize, usize) {
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn nudge(num: &str) -> Option<String> {
    let suffix: String = num
        .chars()
        .rev()
        .take_while(|c| matches!(c, 'u' | 'i' | 'f' | 'h'))
        .collect();
    let body = &num[..num.len() - suffix.len()];
    let is_hex = body.starts_with("0x") || body.starts_with("0X");
    let is_float = !is_hex && (body.contains('.') || body.contains('e') || body.contains('E') || suffix == "f");
    if is_hex {
        let v = u64::from_str_radix(&body[2..], 16).ok()?;
        return Some(format!("0x{:x}{}", v + 1, suffix.chars().rev().collect::<String>()));
    }
    let sfx: String = suffix.chars().rev().collect();
    if is_float {
        let v: f64 = body.parse().ok()?;
        let n = if v == 0.0 { 0.001 } else { v * 1.001 };
        let mut s = format!("{n:?}");
        if !s.contains('.') && !s.contains('e') {
            s += ".0";
        }
        Some(s + &sfx)
    } else {
        let v: u64 = body.parse().ok()?;
        Some(format!("{}{}", v + 1, sfx))
    }
}

/// Every mutant of one file.
pub fn mutants_of(file: &str, src: &str) -> Vec<Mutant> {
    let toks = tokens(src);
    let mut out = Vec::new();
    // Regions not to mutate: attribute arguments and type brackets; and the enclosing fn of
    // each token.
    let n = toks.len();
    let mut skip = vec![false; n];
    let mut function = vec![String::from("<global>"); n];
    let mut generic_close = vec![false; n];
    let mut current_fn = String::from("<global>");
    let mut depth_brace = 0i32;
    let mut k = 0;
    while k < n {
        // Attributes: @name(...) — skip the parenthesised arguments.
        if toks[k].2 == Tok::Punct("@".into()) {
            if k + 2 < n && toks[k + 2].2 == Tok::Punct("(".into()) {
                let mut d = 0;
                let mut j = k + 2;
                while j < n {
                    match &toks[j].2 {
                        Tok::Punct(p) if p == "(" => d += 1,
                        Tok::Punct(p) if p == ")" => {
                            d -= 1;
                            if d == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                    skip[j] = true;
                    j += 1;
                }
            }
        }
        // Type brackets: GENERIC '<' … '>' (nested).
        if let Tok::Ident(id) = &toks[k].2 {
            if GENERIC.contains(&id.as_str()) && k + 1 < n && toks[k + 1].2 == Tok::Punct("<".into()) {
                let mut d = 0;
                let mut j = k + 1;
                while j < n {
                    match &toks[j].2 {
                        Tok::Punct(p) if p == "<" => d += 1,
                        Tok::Punct(p) if p == ">" => {
                            d -= 1;
                            if d == 0 {
                                generic_close[j] = true;
                                skip[j] = true;
                                break;
                            }
                        }
                        Tok::Punct(p) if p == ">>" => {
                            d -= 2;
                            if d <= 0 {
                                skip[j] = true;
                                break;
                            }
                        }
                        _ => {}
                    }
                    skip[j] = true;
                    j += 1;
                }
            }
            if id == "fn" && k + 1 < n {
                if let Tok::Ident(name) = &toks[k + 1].2 {
                    current_fn = name.clone();
                }
            }
            if id == "const" || id == "override" || id == "struct" {
                if depth_brace == 0 {
                    current_fn = "<global>".into();
                }
            }
        }
        match &toks[k].2 {
            Tok::Punct(p) if p == "{" => depth_brace += 1,
            Tok::Punct(p) if p == "}" => {
                depth_brace -= 1;
                if depth_brace == 0 {
                    function[k] = current_fn.clone();
                    current_fn = "<global>".into();
                    k += 1;
                    continue;
                }
            }
            _ => {}
        }
        function[k] = current_fn.clone();
        k += 1;
    }
    let operand_end = |t: &Tok| match t {
        Tok::Ident(_) | Tok::Num(_) => true,
        Tok::Punct(p) => p == ")" || p == "]",
    };
    let mut push = |start: usize, end: usize, replacement: String, op: Operator, k: usize| {
        let (line, column) = line_col(src, start);
        let raw = src.lines().nth(line - 1).unwrap_or("");
        let source_line = raw.trim().to_string();
        let line_start = src[..start].rfind('\n').map_or(0, |i| i + 1);
        let lead = raw.len() - raw.trim_start().len();
        let line_offset = (start - line_start).saturating_sub(lead);
        out.push(Mutant {
            file: file.to_string(),
            start,
            end,
            original: src[start..end].to_string(),
            replacement,
            op,
            line,
            column,
            function: function[k].clone(),
            source_line,
            line_offset,
        });
    };
    for k in 0..n {
        if skip[k] {
            continue;
        }
        let (s, e, t) = &toks[k];
        let prev = if k > 0 { Some(&toks[k - 1].2) } else { None };
        let binary = prev.is_some_and(operand_end);
        match t {
            Tok::Punct(p) => {
                let p = p.as_str();
                match p {
                    "+" | "-" | "*" | "/" if binary => {
                        let r = match p {
                            "+" => "-",
                            "-" => "+",
                            "*" => "/",
                            _ => "*",
                        };
                        push(*s, *e, r.to_string(), Operator::Arith, k);
                    }
                    "<" | ">" | "<=" | ">=" if binary => {
                        let flip = match p {
                            "<" => ">",
                            ">" => "<",
                            "<=" => ">=",
                            _ => "<=",
                        };
                        push(*s, *e, flip.to_string(), Operator::Compare, k);
                        let swap = match p {
                            "<" => "<=",
                            "<=" => "<",
                            ">" => ">=",
                            _ => ">",
                        };
                        push(*s, *e, swap.to_string(), Operator::Boundary, k);
                    }
                    "==" | "!=" if binary => {
                        push(
                            *s,
                            *e,
                            if p == "==" { "!=" } else { "==" }.to_string(),
                            Operator::Compare,
                            k,
                        );
                    }
                    _ => {}
                }
            }
            Tok::Num(num) => {
                if let Some(r) = nudge(num) {
                    push(*s, *e, r, Operator::Literal, k);
                }
            }
            Tok::Ident(id) => {
                let is_def = prev == Some(&Tok::Ident("fn".into()));
                if CLAMPS.contains(&id.as_str()) && !is_def && k + 1 < n && toks[k + 1].2 == Tok::Punct("(".into()) {
                    // The first top-level argument.
                    let mut d = 0;
                    let mut j = k + 1;
                    let mut first_end = None;
                    let mut close = None;
                    while j < n {
                        match &toks[j].2 {
                            Tok::Punct(p) if p == "(" || p == "[" => d += 1,
                            Tok::Punct(p) if p == ")" || p == "]" => {
                                d -= 1;
                                if d == 0 {
                                    close = Some(j);
                                    break;
                                }
                            }
                            Tok::Punct(p) if p == "," && d == 1 && first_end.is_none() => first_end = Some(j),
                            _ => {}
                        }
                        j += 1;
                    }
                    if let Some(c) = close {
                        let arg_end = first_end.unwrap_or(c);
                        let arg = &src[toks[k + 2].0..toks[arg_end].0];
                        push(*s, toks[c].1, format!("({})", arg.trim()), Operator::Clamp, k);
                    }
                }
            }
        }
        let _ = generic_close[k];
    }
    out
}

/// Every mutant of every `.wgsl` file in `dir`, in file order.
pub fn mutants(dir: &Path) -> Result<Vec<Mutant>> {
    let mut all = Vec::new();
    for f in crate::validate::wgsl_files(dir) {
        let src = std::fs::read_to_string(dir.join(&f)).with_context(|| format!("cannot read {f}"))?;
        all.extend(mutants_of(&f, &src));
    }
    Ok(all)
}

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
    /// Why it is equivalent.
    pub why: &'static str,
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
    }
}

const HOST_CLAMPED: &str = "the parameter is already clamped to ±PARAM_LIMIT (NaN replaced) on the host by PostParams::new, whose values are uploaded as they are";
const INTENSITIES: &str = "every caller passes intensities, already in [0, 1] (intensity() clamps with clamp01_3; fs_after_wobble decodes them bit-exactly)";
const MIRRORED: &str = "mirrors the 3×3 neighbourhood: the edge measure is symmetric, the same differences summed in another order (equal within rounding)";
const LOOP_START: &str = "an extra first iteration at −2: wgpu's Restrict bounds checks keep its store inside the array, a later iteration overwrites it, its texture read is clamp-addressed";
const EDGE_GUARD: &str = "(enabled & ENABLE_EDGE) is 0 or 2, so `!= 1u` is always true: the neighbourhood is also loaded when edge darkening is off, and then nothing reads it";
const REPEAT_FIX: &str = "repeat_texel's second reduction and correction selects are reached only with an inexact f32 quotient (Vulkan allows 2.5 ULP); with correctly rounded division (lavapipe) r0 is already in [0, n). The CPU twin replays perturbed quotients (unit test repeat_texel_without_division_is_exact)";

/// The known equivalent mutants (reviewed by hand; see the mutation section of the README).
pub const EQUIVALENT: &[Equivalent] = &[
    eq("common.wgsl", "clamp_param", "min_(max_(x, -PARAM_LIMIT), PARAM_LIMIT)", "", "",
        "every argument is already within ±PARAM_LIMIT: D, d, β, s are clamped on the host (PostParams::new), darken's d is edge_density or density(), |1 + β(I − ½)| ≤ ½·10³⁰ + 1"),
    eq("common.wgsl", "darken", "clamp_param(d, 1.0)", "", "",
        "d is the host-clamped edge_density or a density() (finite, |d| ≤ ½·10³⁰ + 1): neither the clamp nor its NaN value is ever used"),
    eq("common.wgsl", "density", "clamp_param(beta, 0.0)", "", "", HOST_CLAMPED),
    eq("common.wgsl", "wobble_offset", "clamp_param(d, 0.0)", "clamp_param(d, 0.0)", "", HOST_CLAMPED),
    eq("common.wgsl", "wobble_offset", "clamp_param(d, 0.0)", "0.0", "", HOST_CLAMPED),
    eq("common.wgsl", "paper_light", "clamp_param(s, 0.0)", "", "", HOST_CLAMPED),
    eq("common.wgsl", "wobble_offset", "clamp01(paper)", "clamp01(paper)", "",
        "its only caller passes a bilinear sample of the Rgba8Unorm paper, a lerp of values in [0, 1], which correctly rounded arithmetic keeps in [0, 1]"),
    eq("common.wgsl", "edge_measure", "clamp01(n[1][1])", "clamp01(n[1][1])", "", INTENSITIES),
    eq("common.wgsl", "edge_measure", "clamp01(n[0][1])", "clamp01(n[0][1])", "", INTENSITIES),
    eq("common.wgsl", "edge_measure", "clamp01(n[1][0])", "clamp01(n[1][0])", "", INTENSITIES),
    eq("common.wgsl", "edge_measure", "clamp01(n[1][2])", "clamp01(n[1][2])", "", INTENSITIES),
    eq("common.wgsl", "edge_measure", "clamp01(n[2][1])", "clamp01(n[2][1])", "", INTENSITIES),
    eq("common.wgsl", "edge_measure", "clamp01(n[row][col])", "clamp01(n[row][col])", "", INTENSITIES),
    eq("common.wgsl", "bilinear_clamp", "vec2<f32>(-1.0, -1.0)", "1.0", "",
        "lower bound −1 → −1.001: for p in [−1.001, −1) both taps clamp to texel 0 and lerp(t, t, f) is t (NaN for a non-finite t), as at p = −1"),
    eq("common.wgsl", "repeat_texel", "r0 - i32", "-", "+", REPEAT_FIX),
    eq("common.wgsl", "repeat_texel", "(f32(r0) / f32(m))) * m", "*", "/", REPEAT_FIX),
    eq("common.wgsl", "repeat_texel", "select(r1, r1 + m, r1 < 0)", "", "", REPEAT_FIX),
    eq("common.wgsl", "repeat_texel", "r2 - m", "-", "+", REPEAT_FIX),
    eq("common.wgsl", "repeat_texel", "r2 >= m", ">=", ">", REPEAT_FIX),
    eq("common.wgsl", "edge_pixel", "i32(pix.x) + dx", "+", "-", MIRRORED),
    eq("common.wgsl", "edge_pixel", "i32(pix.y) + dy", "+", "-", MIRRORED),
    eq("common.wgsl", "edge_pixel", "var dy = -1", "1", "2", LOOP_START),
    eq("common.wgsl", "edge_pixel", "var dx = -1", "1", "2", LOOP_START),
    eq("common.wgsl", "finish_output", "vec4<f32>(clamp01_3(c), 1.0)", "1.0", "",
        "DIRECT_OUTPUT pipelines render only into the Rgba8Unorm output, which stores 1.001 as 1"),
    eq("copy.wgsl", "fs_output", "vec4<f32>(clamp01_3(c), 1.0)", "1.0", "",
        "fs_output renders only into the Rgba8Unorm output, which stores 1.001 as 1"),
    eq("copy.wgsl", "fs_copy", "", "", "", "fs_copy is the benchmarks' copy floor: only timed, its output is never read"),
    eq("wobble.wgsl", "fs_with_intensity", "vec4<f32>(w, 1.0)", "1.0", "",
        "the split kernel's internal wobbled image: fs_after_wobble reads only its rgb"),
    eq("fused.wgsl", "", "(params.enabled & ENABLE_EDGE) != 0u", "0u", "1u", EDGE_GUARD),
    eq("fused_compute.wgsl", "", "(params.enabled & ENABLE_EDGE) != 0u", "0u", "1u", EDGE_GUARD),
    eq("fused.wgsl", "", "i32(pix.x) + dx", "+", "-", MIRRORED),
    eq("fused.wgsl", "", "i32(pix.y) + dy", "+", "-", MIRRORED),
    eq("fused.wgsl", "", "var dy = -1", "1", "2", LOOP_START),
    eq("fused.wgsl", "", "var dx = -1", "1", "2", LOOP_START),
];

fn covers(line: &str, at: &str, offset: usize, len: usize) -> bool {
    if at.is_empty() {
        return true;
    }
    line.match_indices(at)
        .any(|(p, _)| p <= offset && offset + len <= p + at.len())
}

/// Why `m` is a known equivalent mutant (its [`EQUIVALENT`] entry), if it is one.
pub fn equivalence(m: &Mutant) -> Option<&'static str> {
    equivalent(m).map(|e| e.why)
}

fn equivalent(m: &Mutant) -> Option<&'static Equivalent> {
    EQUIVALENT.iter().find(|e| {
        e.file == m.file
            && (e.function.is_empty() || e.function == m.function)
            && covers(&m.source_line, e.at, m.line_offset, m.original.len())
            && (e.original.is_empty() || e.original == m.original)
            && (e.replacement.is_empty() || e.replacement == m.replacement)
    })
}

/// How a mutant ended.
#[derive(Clone, Debug)]
pub enum Verdict {
    /// naga rejected it (or wgpu did when compiling the renderer): the first line of the
    /// diagnostic.
    KilledByValidate(String),
    /// A property failed: which.
    KilledByProp(String),
    /// A golden case failed: which.
    KilledByGolden(String),
    /// Nothing noticed; `Some(reason)` if it is a known equivalent mutant.
    Survived(Option<&'static str>),
    /// The run itself failed.
    Error(String),
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// The shaders to mutate (`<root>/shaders`); copied, never written.
    pub shaders: PathBuf,
    /// At most this many mutants (spread evenly over all of them); `None`: all.
    pub budget: Option<usize>,
    /// Only mutants whose description contains this.
    pub filter: Option<String>,
    /// Prop cases per pass per mutant.
    pub cases: u32,
    /// Seed of the prop suite.
    pub seed: u64,
    /// Also run the GPU golden cases on survivors of the prop suite.
    pub goldens: bool,
    /// Print one line per mutant.
    pub verbose: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            shaders: crate::paths::root().join("shaders"),
            budget: None,
            filter: None,
            cases: 64,
            seed: crate::prop::DEFAULT_SEED,
            goldens: true,
            verbose: true,
        }
    }
}

/// The outcome of a run.
pub struct Report {
    /// Each mutant and its verdict.
    pub results: Vec<(Mutant, Verdict, Duration)>,
    /// Mutants generated before the budget.
    pub generated: usize,
    /// Wall time.
    pub elapsed: Duration,
}

impl Report {
    fn count(&self, f: impl Fn(&Verdict) -> bool) -> usize {
        self.results.iter().filter(|(_, v, _)| f(v)).count()
    }
    /// Killed by a test (prop or golden).
    pub fn killed_by_tests(&self) -> usize {
        self.count(|v| matches!(v, Verdict::KilledByProp(_) | Verdict::KilledByGolden(_)))
    }
    /// Killed because they do not compile.
    pub fn killed_by_validate(&self) -> usize {
        self.count(|v| matches!(v, Verdict::KilledByValidate(_)))
    }
    /// Survivors known to be equivalent.
    pub fn equivalent(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Survived(Some(_))))
    }
    /// Survivors that are missing tests.
    pub fn missing(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Survived(None)))
    }
    /// Runs that failed.
    pub fn errors(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Error(_)))
    }
    /// `killed / (mutants − equivalent)` over every mutant run, in percent.
    pub fn score(&self) -> f64 {
        let killed = self.killed_by_tests() + self.killed_by_validate();
        let denom = self.results.len() - self.equivalent() - self.errors();
        if denom == 0 {
            100.0
        } else {
            100.0 * killed as f64 / denom as f64
        }
    }
    /// The same over the mutants that compile (what the tests themselves achieve).
    pub fn test_score(&self) -> f64 {
        let denom = self.results.len() - self.equivalent() - self.errors() - self.killed_by_validate();
        if denom == 0 {
            100.0
        } else {
            100.0 * self.killed_by_tests() as f64 / denom as f64
        }
    }

    /// The summary block `cargo xtask mutate` prints.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let n = self.results.len();
        let _ = writeln!(
            s,
            "mutate: {n} mutants run (of {} generated) in {:.0} s",
            self.generated,
            self.elapsed.as_secs_f64()
        );
        let by = |f: &dyn Fn(&Verdict) -> bool| self.count(f);
        let _ = writeln!(
            s,
            "  killed by prop:      {}",
            by(&|v| matches!(v, Verdict::KilledByProp(_)))
        );
        let _ = writeln!(
            s,
            "  killed by golden:    {}",
            by(&|v| matches!(v, Verdict::KilledByGolden(_)))
        );
        let _ = writeln!(
            s,
            "  killed by validate:  {} (do not compile)",
            self.killed_by_validate()
        );
        let _ = writeln!(
            s,
            "  survived:            {} ({} equivalent, {} missing a test)",
            self.equivalent() + self.missing(),
            self.equivalent(),
            self.missing()
        );
        if self.errors() > 0 {
            let _ = writeln!(s, "  errors:              {}", self.errors());
        }
        let raw = 100.0 * (self.killed_by_tests() + self.killed_by_validate()) as f64 / n.max(1) as f64;
        let _ = writeln!(
            s,
            "mutation score: {:.1}% killed of non-equivalent mutants ({:.1}% of those that compile; raw {:.1}% of all)",
            self.score(),
            self.test_score(),
            raw
        );
        let surv: Vec<&(Mutant, Verdict, Duration)> = self
            .results
            .iter()
            .filter(|(_, v, _)| matches!(v, Verdict::Survived(_)))
            .collect();
        if !surv.is_empty() {
            let _ = writeln!(s, "survivors:");
            for (m, v, _) in surv {
                let class = match v {
                    Verdict::Survived(Some(why)) => format!("equivalent: {why}"),
                    _ => "MISSING TEST".to_string(),
                };
                let _ = writeln!(s, "  {}\n      {}\n      [{class}]", m.describe(), m.source_line);
            }
        }
        s
    }
}

/// The prop passes that can see a mutation of `file`: those whose shader modules include it.
fn passes_for(file: &str) -> Vec<String> {
    let v: &[&str] = match file {
        "geometry.wgsl" => &["geometry", "frame"],
        "wobble.wgsl" => &["wobble", "fused", "frame"],
        "edge.wgsl" => &["edge", "frame"],
        "pigment.wgsl" => &["pigment", "pigment-object", "frame"],
        "paper.wgsl" => &["paper", "fused", "frame"],
        "fused.wgsl" | "fused_compute.wgsl" => &["fused", "frame"],
        "copy.wgsl" => &["frame"],
        _ => crate::prop::PASSES,
    };
    v.iter().map(|s| s.to_string()).collect()
}

fn select_budget(all: Vec<Mutant>, budget: Option<usize>) -> Vec<Mutant> {
    match budget {
        Some(b) if b < all.len() => {
            // Evenly spread, deterministic.
            let n = all.len();
            (0..b).map(|i| all[i * n / b].clone()).collect()
        }
        _ => all,
    }
}

/// Copies the `.wgsl` files of `from` into `to`.
fn copy_shaders(from: &Path, to: &Path) -> Result<()> {
    for f in crate::validate::wgsl_files(from) {
        std::fs::copy(from.join(&f), to.join(&f)).with_context(|| format!("copying {f}"))?;
    }
    Ok(())
}

/// Judges one mutant, already written into `dir`.
fn judge(m: &Mutant, dir: &Path, ctx: &inkwash_gpu::GpuContext, opts: &Options) -> Verdict {
    let invalid: Vec<(String, Vec<String>)> = crate::validate::naga_problems(dir)
        .into_iter()
        .filter(|(_, p)| !p.is_empty())
        .collect();
    if let Some((f, p)) = invalid.first() {
        let first = p
            .first()
            .and_then(|d| d.lines().find(|l| l.starts_with("error")))
            .unwrap_or("does not validate");
        return Verdict::KilledByValidate(format!("{f}: {first}"));
    }
    let cfg = crate::prop::Config {
        cases: opts.cases,
        seed: opts.seed,
        passes: passes_for(&m.file),
        shader_dir: Some(dir.to_path_buf()),
        formats: Some(vec![inkwash_gpu::IntermediateFormat::Rgba32Float]),
        shrink: false,
        models: false,
        verbose: false,
        require_gpu: true,
    };
    let results = crate::prop::run_on(&cfg, crate::prop::Gpu::new(ctx.clone(), Some(dir.to_path_buf())));
    for r in &results {
        match &r.status {
            crate::prop::Status::Fail(report) => {
                if report.contains("error: renderer:") {
                    let line = report
                        .lines()
                        .find(|l| l.contains("error: renderer:"))
                        .unwrap_or("renderer creation failed")
                        .trim()
                        .to_string();
                    return Verdict::KilledByValidate(format!("wgpu: {line}"));
                }
                let what = report
                    .lines()
                    .find(|l| l.contains("texels outside") || l.starts_with("error") || l.contains("FAILED ("))
                    .unwrap_or("")
                    .trim()
                    .to_string();
                return Verdict::KilledByProp(format!("prop {}: {what}", r.pass));
            }
            crate::prop::Status::Error(e) => return Verdict::KilledByProp(format!("prop {}: {e}", r.pass)),
            _ => {}
        }
    }
    if opts.goldens {
        let gopts = crate::golden::Options {
            out: std::env::temp_dir().join(format!("inkwash-mutate-golden-{}", std::process::id())),
            bless: false,
            filter: None,
            require_gpu: true,
            verbose: false,
            ..crate::golden::Options::default()
        };
        let engines = crate::golden::Engines::with_shader_dir(dir);
        match crate::golden::run_with(&gopts, engines, &|c| c.backend == crate::golden::case::CaseBackend::Gpu) {
            Ok(summary) => {
                let _ = std::fs::remove_dir_all(&gopts.out);
                if let Some(r) = summary.results.iter().find(|r| r.status.is_failure()) {
                    return Verdict::KilledByGolden(format!("golden {}", r.case.name));
                }
            }
            Err(e) => return Verdict::Error(format!("golden: {e:#}")),
        }
    }
    Verdict::Survived(equivalent(m).map(|e| e.why))
}

/// Runs the mutants of `opts.shaders` selected by the filter and the budget.
pub fn run(opts: &Options) -> Result<Report> {
    let all = mutants(&opts.shaders)?;
    let generated = all.len();
    let all: Vec<Mutant> = match &opts.filter {
        Some(f) => all.into_iter().filter(|m| m.describe().contains(f.as_str())).collect(),
        None => all,
    };
    let mut r = run_mutants(opts, select_budget(all, opts.budget))?;
    r.generated = generated;
    Ok(r)
}

/// Runs the given mutants (of files in `opts.shaders`).
pub fn run_mutants(opts: &Options, selected: Vec<Mutant>) -> Result<Report> {
    let start = Instant::now();
    let generated = selected.len();
    let ctx = crate::prop::context(true)?.context("mutation testing needs a GPU adapter")?;
    // The copy: a fresh temporary directory, removed when `tmp` drops (also on panic). The
    // tree's shaders/ is only ever read.
    let tmp = tempfile::Builder::new()
        .prefix("inkwash-mutate-")
        .tempdir()
        .context("creating a temporary directory")?;
    let dir = tmp.path().to_path_buf();
    copy_shaders(&opts.shaders, &dir)?;
    let originals: Vec<(String, String)> = crate::validate::wgsl_files(&dir)
        .into_iter()
        .map(|f| {
            let s = std::fs::read_to_string(dir.join(&f)).unwrap_or_default();
            (f, s)
        })
        .collect();
    // The baseline: the unmutated copy must pass everything a mutant is judged by, or every
    // mutant would count as killed.
    if !selected.is_empty() {
        let baseline = Mutant {
            file: "common.wgsl".into(),
            start: 0,
            end: 0,
            original: String::new(),
            replacement: String::new(),
            op: Operator::Literal,
            line: 1,
            column: 1,
            function: "<baseline>".into(),
            source_line: String::new(),
            line_offset: 0,
        };
        match judge(&baseline, &dir, &ctx, opts) {
            Verdict::Survived(_) => {}
            v => anyhow::bail!(
                "the unmutated shaders fail the suite a mutant is judged by ({v:?}); with --cases {} every \
                 mutant would count as killed: fix that first, or run fewer cases",
                opts.cases
            ),
        }
    }
    let mut results = Vec::new();
    let total = selected.len();
    for (i, m) in selected.into_iter().enumerate() {
        let t = Instant::now();
        let src = originals
            .iter()
            .find(|(f, _)| *f == m.file)
            .map(|(_, s)| s.clone())
            .unwrap_or_default();
        std::fs::write(dir.join(&m.file), m.apply(&src))
            .with_context(|| format!("writing the mutant of {}", m.file))?;
        let verdict = judge(&m, &dir, &ctx, opts);
        std::fs::write(dir.join(&m.file), &src).with_context(|| format!("restoring {}", m.file))?;
        let dt = t.elapsed();
        if opts.verbose {
            let v = match &verdict {
                Verdict::KilledByValidate(w) => format!("killed by validate ({w})"),
                Verdict::KilledByProp(w) => format!("killed ({w})"),
                Verdict::KilledByGolden(w) => format!("killed ({w})"),
                Verdict::Survived(Some(_)) => "SURVIVED (known equivalent)".to_string(),
                Verdict::Survived(None) => "SURVIVED".to_string(),
                Verdict::Error(e) => format!("ERROR {e}"),
            };
            eprintln!(
                "mutant {}/{total} {}: {v} [{:.1} s]",
                i + 1,
                m.describe(),
                dt.as_secs_f64()
            );
        }
        results.push((m, verdict, dt));
    }
    drop(tmp);
    Ok(Report {
        results,
        generated,
        elapsed: start.elapsed(),
    })
}
