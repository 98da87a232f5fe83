//! The WGSL sources, the include step that composes `common.wgsl` into each pass, and naga
//! validation with diagnostics that point at the right file, line and column.
//!
//! # The include step
//!
//! A line whose trimmed text is `//#include NAME.wgsl` is replaced by the composed text of
//! `shaders/NAME.wgsl` (recursively; each file is included at most once per module, and a
//! cycle is an error). It is a comment, so each file is also plain WGSL to editors. The
//! composition keeps a source map ([`Composed::segments`]) from byte ranges of the composed
//! text back to the files, which [`validate`] uses to render naga's diagnostics against the
//! file the error is really in.
//!
//! The sources are compiled into the crate with `include_str!` ([`SHADER_FILES`]), so the
//! binary does not need the `shaders/` directory; [`compose_from_dir`] composes the files on
//! disk instead (for tools that edit them, e.g. mutation testing).
//!
//! See also: `shaders/*.wgsl`, [`crate::passes::LAYOUTS`] (the bind group layouts the Rust
//! side creates for each file).

use crate::error::GpuError;
use std::path::Path;

/// One WGSL file of `shaders/`, embedded at compile time.
#[derive(Clone, Copy, Debug)]
pub struct ShaderFile {
    /// File name, e.g. `"wobble.wgsl"`.
    pub name: &'static str,
    /// The file's text.
    pub source: &'static str,
}

macro_rules! shader_file {
    ($name:literal) => {
        ShaderFile {
            name: $name,
            source: include_str!(concat!("../../../shaders/", $name)),
        }
    };
}

/// Every file of `shaders/` (checked by `cargo xtask tidy`): `common.wgsl` (what every pass
/// shares), one `<pass>.lib.wgsl` of functions per post pass and `fused.lib.wgsl` (included
/// only), one file per pass of [`inkwash_math::PASSES`], `copy.wgsl`, `fused.wgsl` and
/// `fused_compute.wgsl`.
pub const SHADER_FILES: &[ShaderFile] = &[
    shader_file!("common.wgsl"),
    shader_file!("wobble.lib.wgsl"),
    shader_file!("edge.lib.wgsl"),
    shader_file!("pigment.lib.wgsl"),
    shader_file!("paper.lib.wgsl"),
    shader_file!("fused.lib.wgsl"),
    shader_file!("geometry.wgsl"),
    shader_file!("wobble.wgsl"),
    shader_file!("edge.wgsl"),
    shader_file!("pigment.wgsl"),
    shader_file!("paper.wgsl"),
    shader_file!("copy.wgsl"),
    shader_file!("fused.wgsl"),
    shader_file!("fused_compute.wgsl"),
];

/// The files that are compiled as shader modules (every file but `common.wgsl` and the
/// `*.lib.wgsl` files, which are only included).
pub const MODULE_FILES: &[&str] = &[
    "geometry.wgsl",
    "wobble.wgsl",
    "edge.wgsl",
    "pigment.wgsl",
    "paper.wgsl",
    "copy.wgsl",
    "fused.wgsl",
    "fused_compute.wgsl",
];

/// The embedded text of `shaders/<name>`, if it is one of [`SHADER_FILES`].
pub fn builtin_source(name: &str) -> Option<&'static str> {
    SHADER_FILES.iter().find(|f| f.name == name).map(|f| f.source)
}

/// A contiguous byte range of the composed text that comes from one file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Segment {
    /// The file the bytes come from, e.g. `"common.wgsl"`.
    pub file: String,
    /// Start of the range in the composed text (bytes).
    pub composed_start: usize,
    /// End (exclusive) of the range in the composed text (bytes).
    pub composed_end: usize,
    /// Where the range starts in the file (bytes).
    pub file_start: usize,
}

/// A composed shader module: the text handed to naga / wgpu, and its source map.
#[derive(Clone, Debug)]
pub struct Composed {
    /// The root file, e.g. `"wobble.wgsl"`.
    pub name: String,
    /// The composed WGSL.
    pub source: String,
    /// Source map, in composed order, covering the whole text.
    pub segments: Vec<Segment>,
    /// Every file that took part, with its own text (the root first).
    pub files: Vec<(String, String)>,
}

/// A position in one of the original files.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileLocation {
    /// The file, e.g. `"common.wgsl"`.
    pub file: String,
    /// Byte offset in the file.
    pub offset: usize,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl Composed {
    /// Maps a byte offset of the composed text to the file, line and column it came from.
    pub fn locate(&self, composed_offset: usize) -> Option<FileLocation> {
        let seg = self
            .segments
            .iter()
            .find(|s| composed_offset >= s.composed_start && composed_offset < s.composed_end)
            .or_else(|| self.segments.last().filter(|s| composed_offset == s.composed_end))?;
        let offset = seg.file_start + (composed_offset - seg.composed_start);
        let text = &self.files.iter().find(|(n, _)| *n == seg.file)?.1;
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Some(FileLocation {
            file: seg.file.clone(),
            offset,
            line,
            column,
        })
    }

    fn file_index(&self, name: &str) -> usize {
        self.files.iter().position(|(n, _)| n == name).unwrap_or(0)
    }
}

const INCLUDE: &str = "//#include ";

/// Composes `name` by resolving its `//#include` lines with `lookup` (file name → text).
///
/// # Errors
/// [`GpuError::Shader`] for a missing file, a cycle or a malformed include line.
pub fn compose(name: &str, lookup: &dyn Fn(&str) -> Option<String>) -> Result<Composed, GpuError> {
    let mut c = Composed {
        name: name.to_string(),
        source: String::new(),
        segments: Vec::new(),
        files: Vec::new(),
    };
    let mut stack = Vec::new();
    compose_into(&mut c, name, lookup, &mut stack)?;
    Ok(c)
}

fn compose_into(
    c: &mut Composed,
    name: &str,
    lookup: &dyn Fn(&str) -> Option<String>,
    stack: &mut Vec<String>,
) -> Result<(), GpuError> {
    if stack.iter().any(|s| s == name) {
        return Err(GpuError::Shader {
            file: format!("shaders/{}", stack.last().map_or(name, |s| s.as_str())),
            message: format!("include cycle: {} -> {name}", stack.join(" -> ")),
        });
    }
    if c.files.iter().any(|(n, _)| n == name) {
        return Ok(()); // included once already
    }
    let text = lookup(name).ok_or_else(|| GpuError::Shader {
        file: format!("shaders/{}", stack.last().map_or(name, |s| s.as_str())),
        message: format!("cannot find shaders/{name}"),
    })?;
    c.files.push((name.to_string(), text.clone()));
    stack.push(name.to_string());
    let mut pos = 0; // start of the not yet emitted part of `text`
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix(INCLUDE) {
            let target = rest.trim();
            if target.is_empty() || target.contains(char::is_whitespace) {
                let loc_line = text[..line_start].matches('\n').count() + 1;
                return Err(GpuError::Shader {
                    file: format!("shaders/{name}"),
                    message: format!("shaders/{name}:{loc_line}: malformed include line {trimmed:?}"),
                });
            }
            push_segment(c, name, &text[pos..line_start], pos);
            compose_into(c, target, lookup, stack)?;
            if !c.source.ends_with('\n') {
                // Keep line structure: the include line's own newline is not emitted.
                push_segment(c, name, "\n", line_start + line.len() - 1);
            }
            pos = line_start + line.len();
        }
        line_start += line.len();
    }
    push_segment(c, name, &text[pos..], pos);
    stack.pop();
    Ok(())
}

fn push_segment(c: &mut Composed, file: &str, text: &str, file_start: usize) {
    if text.is_empty() {
        return;
    }
    let start = c.source.len();
    c.source.push_str(text);
    c.segments.push(Segment {
        file: file.to_string(),
        composed_start: start,
        composed_end: c.source.len(),
        file_start,
    });
}

/// Composes one of the embedded [`SHADER_FILES`].
///
/// # Errors
/// [`GpuError::Shader`] if `name` or one of its includes is not embedded.
pub fn compose_builtin(name: &str) -> Result<Composed, GpuError> {
    compose(name, &|n| builtin_source(n).map(str::to_string))
}

/// Composes `dir/name`, reading the included files from `dir` too.
///
/// # Errors
/// [`GpuError::Shader`] if a file cannot be read.
pub fn compose_from_dir(dir: &Path, name: &str) -> Result<Composed, GpuError> {
    compose(name, &|n| std::fs::read_to_string(dir.join(n)).ok())
}

/// The naga validation capabilities that match the device features the pipeline requests
/// ([`crate::context::requested_features`]).
///
/// The pipeline uses no shader-visible optional feature (`TIMESTAMP_QUERY` is host-side only),
/// so this is the strictest set, [`naga::valid::Capabilities::empty`], unless the caller passes
/// features that map to capabilities (then those are added as wgpu maps them).
pub fn naga_capabilities(features: wgpu::Features) -> naga::valid::Capabilities {
    use naga::valid::Capabilities as C;
    let mut caps = C::empty();
    if features.contains(wgpu::Features::SHADER_F16) {
        caps |= C::SHADER_FLOAT16;
    }
    if features.contains(wgpu::Features::SHADER_F64) {
        caps |= C::FLOAT64;
    }
    if features.contains(wgpu::Features::IMMEDIATES) {
        caps |= C::IMMEDIATES;
    }
    caps
}

/// A shader error located in its original file.
#[derive(Clone, Debug)]
pub struct ShaderDiagnostic {
    /// Where the primary label is (the root file at 1:1 when naga gives no span).
    pub location: FileLocation,
    /// naga's one-line message.
    pub message: String,
    /// The full rendered diagnostic: `error: …`, `┌─ shaders/file.wgsl:line:col`, the source
    /// line and a caret, plus notes.
    pub rendered: String,
}

impl ShaderDiagnostic {
    /// As a [`GpuError::Shader`].
    pub fn into_error(self) -> GpuError {
        GpuError::Shader {
            file: format!("shaders/{}", self.location.file),
            message: self.rendered,
        }
    }
}

/// Parses and validates a composed module with naga.
///
/// # Errors
/// The first parse or validation error, rendered with codespan against the original file
/// (`shaders/common.wgsl:LINE:COL` for an error inside an included helper).
pub fn validate(
    composed: &Composed,
    caps: naga::valid::Capabilities,
) -> Result<(naga::Module, naga::valid::ModuleInfo), Box<ShaderDiagnostic>> {
    let module = naga::front::wgsl::parse_str(&composed.source).map_err(|e| {
        let labels: Vec<_> = e.labels().map(|(s, m)| (s, m.to_string())).collect();
        let notes: Vec<_> = e.notes().map(|n| format!("note: {n}")).collect();
        Box::new(diagnostic(composed, e.message(), &labels, notes))
    })?;
    let mut validator = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    let info = validator.validate(&module).map_err(|e| {
        let labels: Vec<_> = e.spans().cloned().collect();
        let mut notes = Vec::new();
        let mut source: &dyn std::error::Error = e.as_inner();
        while let Some(next) = source.source() {
            notes.push(next.to_string());
            source = next;
        }
        Box::new(diagnostic(composed, &e.as_inner().to_string(), &labels, notes))
    })?;
    Ok((module, info))
}

/// Composes and validates an embedded module, as a [`GpuError`].
///
/// # Errors
/// [`GpuError::Shader`] on any composition, parse or validation error.
pub fn compose_and_validate(name: &str, caps: naga::valid::Capabilities) -> Result<Composed, GpuError> {
    let c = compose_builtin(name)?;
    validate(&c, caps).map_err(|d| d.into_error())?;
    Ok(c)
}

fn diagnostic(
    composed: &Composed,
    message: &str,
    labels: &[(naga::Span, String)],
    notes: Vec<String>,
) -> ShaderDiagnostic {
    use codespan_reporting::diagnostic::{Diagnostic, Label};
    use codespan_reporting::files::SimpleFiles;
    let mut files = SimpleFiles::new();
    let ids: Vec<usize> = composed
        .files
        .iter()
        .map(|(n, t)| files.add(format!("shaders/{n}"), t.clone()))
        .collect();
    let mut cs_labels = Vec::new();
    let mut primary: Option<FileLocation> = None;
    for (i, (span, text)) in labels.iter().enumerate() {
        let Some(range) = span.to_range() else {
            continue;
        };
        let (Some(start), Some(end)) = (composed.locate(range.start), composed.locate(range.end)) else {
            continue;
        };
        let id = ids[composed.file_index(&start.file)];
        let end_off = if end.file == start.file {
            end.offset.max(start.offset)
        } else {
            start.offset
        };
        let label = if i == 0 {
            Label::primary(id, start.offset..end_off)
        } else {
            Label::secondary(id, start.offset..end_off)
        };
        cs_labels.push(label.with_message(text.clone()));
        if primary.is_none() {
            primary = Some(start);
        }
    }
    let d = Diagnostic::error()
        .with_message(message.to_string())
        .with_labels(cs_labels)
        .with_notes(notes);
    let config = codespan_reporting::term::Config::default();
    let rendered = codespan_reporting::term::emit_into_string(&config, &files, &d)
        .unwrap_or_else(|e| format!("error: {message} (could not render: {e})"));
    let location = primary.unwrap_or(FileLocation {
        file: composed.name.clone(),
        offset: 0,
        line: 1,
        column: 1,
    });
    ShaderDiagnostic {
        location,
        message: message.to_string(),
        rendered,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(files: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |n| files.iter().find(|(f, _)| *f == n).map(|(_, t)| t.to_string())
    }

    #[test]
    fn every_module_composes_and_validates() {
        let caps = naga_capabilities(crate::context::requested_features(wgpu::Features::all()));
        for name in MODULE_FILES {
            let c = compose_builtin(name).unwrap();
            if let Err(d) = validate(&c, caps) {
                panic!("{}", d.rendered);
            }
        }
    }

    #[test]
    fn every_file_on_disk_is_embedded() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.ends_with(".wgsl"))
            .collect();
        on_disk.sort();
        let mut embedded: Vec<String> = SHADER_FILES.iter().map(|f| f.name.to_string()).collect();
        embedded.sort();
        assert_eq!(on_disk, embedded);
        for f in SHADER_FILES {
            assert_eq!(
                std::fs::read_to_string(dir.join(f.name)).unwrap(),
                f.source,
                "{}",
                f.name
            );
        }
    }

    #[test]
    fn source_map_points_into_included_file() {
        static FILES: &[(&str, &str)] = &[
            ("a.wgsl", "// a\n//#include b.wgsl\nfn a() {}\n"),
            ("b.wgsl", "fn b() {}\nfn c() {}\n"),
        ];
        let c = compose("a.wgsl", &lookup(FILES)).unwrap();
        assert_eq!(c.source, "// a\nfn b() {}\nfn c() {}\nfn a() {}\n");
        let at = |s: &str| c.locate(c.source.find(s).unwrap()).unwrap();
        assert_eq!(
            (at("fn c").file.as_str(), at("fn c").line, at("fn c").column),
            ("b.wgsl", 2, 1)
        );
        assert_eq!((at("fn a").file.as_str(), at("fn a").line), ("a.wgsl", 3));
        assert_eq!((at("// a").file.as_str(), at("// a").line), ("a.wgsl", 1));
    }

    #[test]
    fn include_once_and_cycles() {
        static ONCE: &[(&str, &str)] = &[
            ("a.wgsl", "//#include b.wgsl\n//#include b.wgsl\nfn a() {}\n"),
            ("b.wgsl", "fn b() {}\n"),
        ];
        let c = compose("a.wgsl", &lookup(ONCE)).unwrap();
        assert_eq!(c.source.matches("fn b()").count(), 1);
        static CYCLE: &[(&str, &str)] = &[("a.wgsl", "//#include b.wgsl\n"), ("b.wgsl", "//#include a.wgsl\n")];
        let e = compose("a.wgsl", &lookup(CYCLE)).unwrap_err().to_string();
        assert!(e.contains("include cycle"), "{e}");
        static MISSING: &[(&str, &str)] = &[("a.wgsl", "//#include nope.wgsl\n")];
        let e = compose("a.wgsl", &lookup(MISSING)).unwrap_err().to_string();
        assert!(e.contains("cannot find shaders/nope.wgsl"), "{e}");
    }

    #[test]
    fn diagnostics_name_the_included_file_and_line() {
        static FILES: &[(&str, &str)] = &[
            (
                "p.wgsl",
                "//#include h.wgsl\n@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4<f32>(h()); }\n",
            ),
            (
                "h.wgsl",
                "fn ok() -> f32 { return 1.0; }\nfn h() -> f32 { return undefined_thing; }\n",
            ),
        ];
        let c = compose("p.wgsl", &lookup(FILES)).unwrap();
        let d = validate(&c, naga::valid::Capabilities::empty()).unwrap_err();
        assert_eq!(d.location.file, "h.wgsl");
        assert_eq!(d.location.line, 2);
        assert!(d.rendered.contains("shaders/h.wgsl:2:"), "{}", d.rendered);
        assert!(d.rendered.contains("undefined_thing"), "{}", d.rendered);

        // A validation (not parse) error in the root file keeps the root's own line numbers.
        static BAD: &[(&str, &str)] = &[
            (
                "p.wgsl",
                "//#include h.wgsl\n\nfn f() -> f32 { let x: u32 = 1u; return x; }\n",
            ),
            ("h.wgsl", "fn h() -> f32 { return 1.0; }\n"),
        ];
        let c = compose("p.wgsl", &lookup(BAD)).unwrap();
        let d = validate(&c, naga::valid::Capabilities::empty()).unwrap_err();
        assert_eq!(d.location.file, "p.wgsl", "{}", d.rendered);
        assert_eq!(d.location.line, 3, "{}", d.rendered);
    }

    /// Helpers live once (in common.wgsl or their pass file); entry points (`fn` after an
    /// `@vertex` / `@fragment` / `@compute` attribute line) are per module and exempt.
    #[test]
    fn no_function_is_defined_twice_across_files() {
        let mut seen: Vec<(String, &str)> = Vec::new();
        for f in SHADER_FILES {
            let mut prev = "";
            for line in f.source.lines() {
                let t = line.trim_start();
                let entry = ["@vertex", "@fragment", "@compute"].iter().any(|a| prev.starts_with(a));
                if !t.is_empty() {
                    prev = t;
                }
                if entry {
                    continue;
                }
                if let Some(rest) = t.strip_prefix("fn ") {
                    let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                    if let Some((_, other)) = seen.iter().find(|(n, _)| *n == name) {
                        panic!("fn {name} is defined in both {other} and {}", f.name);
                    }
                    seen.push((name, f.name));
                }
            }
        }
    }
}
