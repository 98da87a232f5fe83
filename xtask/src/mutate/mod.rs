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
//!
//! | module | what |
//! |---|---|
//! | [`generate`] | the mutant generators: a WGSL tokenizer and the operators' edits |
//! | [`equivalents`] | the known equivalent mutants ([`EQUIVALENT`]) |
//! | [`judge`] | the judging and the run loop (`--jobs` workers) |
//! | [`journal`] | `--journal FILE`: every verdict appended as it comes, reused on a rerun |
//! | [`report`] | the verdicts and the score |

pub mod equivalents;
pub mod generate;
pub mod journal;
pub mod judge;
pub mod report;

pub use equivalents::{equivalence, known_survivor, Equivalent, Kind, EQUIVALENT};
pub use generate::{mutants, mutants_of};
pub use judge::{run, run_mutants, Options};
pub use report::{Judged, Report, Verdict};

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
