//! `cargo xtask validate`: every `shaders/*.wgsl` module composed (with `common.wgsl`),
//! parsed and validated by naga under the Capabilities of the features the pipeline
//! requests; each module's reflected interface (entry points, bind group 0) checked against
//! the layouts the Rust side creates (`inkwash_gpu::passes::LAYOUTS` and `COMPUTE_LAYOUTS`);
//! and the parity checks of [`crate::tidy`] (`pass-parity`, `wgsl-duplicate-fn`), reused,
//! not repeated.
//!
//! Everything here goes through `inkwash_gpu::shader` (`compose_from_dir`, `validate`,
//! `naga_capabilities`): the composition and the diagnostics are the ones the renderer uses.
//! Errors are naga's own rendered diagnostics (`error: …`, `┌─ shaders/common.wgsl:L:C`, the
//! source line and a caret); a layout mismatch prints both sides, naga's reflection of the
//! WGSL next to the Rust layout.
//!
//! `xtask/tests/validate.rs` runs [`run`] on `shaders/` under `cargo test`; `cargo xtask
//! mutate` uses [`naga_problems`] to classify mutants that do not compile.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use inkwash_gpu::passes::{BindingKind, ComputeLayout, PassLayout, COMPUTE_LAYOUTS, LAYOUTS};
use inkwash_gpu::shader::{self, Composed};

/// One check's result: its name and the problems found (empty = passed). A problem may span
/// several lines (a rendered diagnostic, a two-sided table).
#[derive(Clone, Debug)]
pub struct CheckResult {
    /// `naga shaders/edge.wgsl`, `layout edge`, `tidy pass-parity`, …
    pub name: String,
    /// What passed, one line (printed on success).
    pub summary: String,
    /// The problems.
    pub problems: Vec<String>,
}

/// The outcome of `cargo xtask validate`.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Every check, in order.
    pub checks: Vec<CheckResult>,
}

impl Report {
    /// Checks without problems.
    pub fn passed(&self) -> usize {
        self.checks.iter().filter(|c| c.problems.is_empty()).count()
    }
    /// Checks with problems.
    pub fn failed(&self) -> usize {
        self.checks.len() - self.passed()
    }
    /// Every problem, prefixed with its check's name.
    pub fn problems(&self) -> Vec<String> {
        self.checks
            .iter()
            .flat_map(|c| c.problems.iter().map(move |p| format!("{}: {p}", c.name)))
            .collect()
    }
}

/// The naga capabilities the modules are validated with: those of the features the pipeline
/// requests (`context::requested_features`), for the richest adapter (`Features::all()`)
/// and for the poorest (`Features::empty()`), deduplicated. Today both are
/// `Capabilities::empty()` (the only optional feature requested, `TIMESTAMP_QUERY`, is
/// host-side), so every module must validate with no optional capability at all.
pub fn capability_sets() -> Vec<(&'static str, naga::valid::Capabilities)> {
    let mut sets: Vec<(&'static str, naga::valid::Capabilities)> = Vec::new();
    for (what, adapter) in [
        (
            "requested by the pipeline on an adapter with every feature",
            wgpu::Features::all(),
        ),
        (
            "requested by the pipeline on an adapter with no optional feature",
            wgpu::Features::empty(),
        ),
    ] {
        let caps = shader::naga_capabilities(inkwash_gpu::context::requested_features(adapter));
        if !sets.iter().any(|(_, c)| *c == caps) {
            sets.push((what, caps));
        }
    }
    sets
}

/// The `.wgsl` files of `dir`, sorted by name.
pub fn wgsl_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok()?.file_name().into_string().ok())
                .filter(|n| n.ends_with(".wgsl"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The module files of `dir`: every `.wgsl` file that no other file `//#include`s
/// (`common.wgsl` is only included). Files that fail to compose count as modules.
pub fn module_files(dir: &Path) -> Vec<String> {
    let files = wgsl_files(dir);
    let mut included = BTreeSet::new();
    for f in &files {
        if let Ok(c) = shader::compose_from_dir(dir, f) {
            for (n, _) in c.files.iter().skip(1) {
                included.insert(n.clone());
            }
        }
    }
    files.into_iter().filter(|f| !included.contains(f)).collect()
}

/// The text naga validates for `file` as the renderer builds it: the composed source, and for
/// a compute module with storage textures also one variant per intermediate format (the
/// renderer substitutes the storage format, `passes::storage_format_source`).
fn variants(composed: &Composed) -> Vec<(String, Composed)> {
    let mut v = vec![("as written".to_string(), composed.clone())];
    if composed.source.contains(inkwash_gpu::passes::DECLARED_STORAGE_FORMAT) {
        for f in inkwash_gpu::IntermediateFormat::ALL {
            let mut c = composed.clone();
            c.source = inkwash_gpu::passes::storage_format_source(&c.source, f.wgpu());
            if c.source != composed.source {
                v.push((format!("storage format {}", f.name()), c));
            }
        }
    }
    v
}

/// Composes and validates one module file of `dir` under every [`capability_sets`] entry:
/// the parsed module and its info (of the first set), or the rendered diagnostics.
pub fn validate_file(dir: &Path, file: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), Vec<String>> {
    let composed = shader::compose_from_dir(dir, file).map_err(|e| vec![e.to_string()])?;
    let mut first = None;
    let mut problems = Vec::new();
    for (what, caps) in capability_sets() {
        for (variant, c) in variants(&composed) {
            match shader::validate(&c, caps) {
                Ok(m) => {
                    if first.is_none() {
                        first = Some(m);
                    }
                }
                Err(d) => {
                    let mut p = String::new();
                    let _ = writeln!(p, "does not validate ({variant}; capabilities {caps:?}, {what}):");
                    p += d.rendered.trim_end();
                    problems.push(p);
                }
            }
        }
    }
    match (problems.is_empty(), first) {
        (true, Some(m)) => Ok(m),
        _ => Err(problems),
    }
}

/// Naga validation of every module of `dir`: `(file, problems)`. What `cargo xtask mutate`
/// uses to tell a mutant that does not compile.
pub fn naga_problems(dir: &Path) -> Vec<(String, Vec<String>)> {
    module_files(dir)
        .into_iter()
        .map(|f| {
            let p = validate_file(dir, &f).err().unwrap_or_default();
            (f, p)
        })
        .collect()
}

/// One binding as either side describes it, for comparison and printing.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Binding {
    group: u32,
    binding: u32,
    name: String,
    kind: String,
}

fn rust_kind(kind: BindingKind) -> String {
    match kind {
        BindingKind::Uniform { size } => format!("uniform, {size} bytes"),
        BindingKind::Texture => "texture_2d<f32> (unfilterable float, textureLoad)".to_string(),
        BindingKind::Depth => "texture_depth_2d".to_string(),
        BindingKind::Uint => "texture_2d<u32> (textureLoad)".to_string(),
        BindingKind::Storage => "storage, read, array".to_string(),
    }
}

fn storage_kind(format: &str) -> String {
    format!("texture_storage_2d<{format}, write>")
}

/// The bindings of `module` as naga reflects them, in the vocabulary of [`rust_kind`].
fn naga_bindings(module: &naga::Module) -> Vec<(Binding, naga::Handle<naga::GlobalVariable>)> {
    let mut v = Vec::new();
    for (h, g) in module.global_variables.iter() {
        let Some(rb) = &g.binding else { continue };
        let ty = &module.types[g.ty];
        let kind = match (&g.space, &ty.inner) {
            (naga::AddressSpace::Uniform, inner) => {
                format!("uniform, {} bytes", inner.size(module.to_ctx()))
            }
            (
                _,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class:
                        naga::ImageClass::Sampled {
                            kind: naga::ScalarKind::Float,
                            multi: false,
                        },
                },
            ) => "texture_2d<f32> (unfilterable float, textureLoad)".to_string(),
            (
                _,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class:
                        naga::ImageClass::Sampled {
                            kind: naga::ScalarKind::Uint,
                            multi: false,
                        },
                },
            ) => "texture_2d<u32> (textureLoad)".to_string(),
            (
                _,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: naga::ImageClass::Depth { multi: false },
                },
            ) => "texture_depth_2d".to_string(),
            (
                _,
                naga::TypeInner::Image {
                    dim: naga::ImageDimension::D2,
                    arrayed: false,
                    class: naga::ImageClass::Storage { format, access },
                },
            ) if *access == naga::StorageAccess::STORE => storage_kind(&format!("{format:?}").to_ascii_lowercase()),
            (naga::AddressSpace::Storage { access }, naga::TypeInner::Array { .. })
                if *access == naga::StorageAccess::LOAD =>
            {
                "storage, read, array".to_string()
            }
            (space, inner) => format!("{space:?} {inner:?}"),
        };
        v.push((
            Binding {
                group: rb.group,
                binding: rb.binding,
                name: g.name.clone().unwrap_or_default(),
                kind,
            },
            h,
        ));
    }
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// The stages the Rust side makes each binding visible to (`Pipelines::layouts_of`: uniforms
/// to vertex and fragment, textures to fragment; every compute binding to compute). The
/// layout data does not carry visibility, so this restates that rule; a texture read in a
/// vertex stage, say, fails here rather than at pipeline creation.
fn visible_to(kind: &str, compute: bool, stage: naga::ShaderStage) -> bool {
    if compute {
        return stage == naga::ShaderStage::Compute;
    }
    match stage {
        naga::ShaderStage::Fragment => true,
        naga::ShaderStage::Vertex => kind.starts_with("uniform"),
        _ => false,
    }
}

fn table(naga_side: &[Binding], rust_side: &[Binding]) -> String {
    let mut keys: Vec<(u32, u32)> = naga_side
        .iter()
        .chain(rust_side)
        .map(|b| (b.group, b.binding))
        .collect();
    keys.sort();
    keys.dedup();
    let fmt = |b: Option<&Binding>| b.map_or("—".to_string(), |b| format!("{}: {}", b.name, b.kind));
    let mut s = format!(
        "    {:<10} {:<58} {}\n",
        "group/bind", "naga reflection of the WGSL", "Rust layout (inkwash_gpu::passes)"
    );
    for (g, b) in keys {
        let n = naga_side.iter().find(|x| (x.group, x.binding) == (g, b));
        let r = rust_side.iter().find(|x| (x.group, x.binding) == (g, b));
        let mark = if n == r { " " } else { "≠" };
        let _ = writeln!(s, "  {mark} {:<10} {:<58} {}", format!("{g}/{b}"), fmt(n), fmt(r));
    }
    s
}

/// What a Rust layout declares, uniformly for render and compute layouts.
struct Declared {
    name: &'static str,
    file: &'static str,
    compute: bool,
    /// (entry point, stage, workgroup size for compute).
    entries: Vec<(&'static str, naga::ShaderStage, Option<[u32; 3]>)>,
    bindings: Vec<Binding>,
}

fn declared_render(l: &PassLayout) -> Declared {
    let mut entries = vec![(l.vertex_entry, naga::ShaderStage::Vertex, None)];
    entries.extend(
        l.fragment_entries
            .iter()
            .map(|f| (*f, naga::ShaderStage::Fragment, None)),
    );
    Declared {
        name: l.name,
        file: l.file,
        compute: false,
        entries,
        bindings: declared_bindings(l.bindings),
    }
}

/// The Rust side's bindings of group 0, as compared with naga's.
fn declared_bindings(bindings: &[inkwash_gpu::passes::BindingLayout]) -> Vec<Binding> {
    bindings
        .iter()
        .map(|b| Binding {
            group: 0,
            binding: b.binding,
            name: b.name.to_string(),
            kind: rust_kind(b.kind),
        })
        .collect()
}

fn declared_compute(l: &ComputeLayout) -> Declared {
    let mut bindings = declared_bindings(l.bindings);
    // Declared in the file with the placeholder format the renderer substitutes.
    let declared = inkwash_gpu::passes::DECLARED_STORAGE_FORMAT;
    let format = declared
        .trim_start_matches("texture_storage_2d<")
        .split(',')
        .next()
        .unwrap_or(declared)
        .to_string();
    bindings.extend(l.storage_textures.iter().map(|&(binding, name)| Binding {
        group: 0,
        binding,
        name: name.to_string(),
        kind: storage_kind(&format),
    }));
    bindings.sort();
    Declared {
        name: l.name,
        file: l.file,
        compute: true,
        entries: vec![(
            l.entry,
            naga::ShaderStage::Compute,
            Some([l.workgroup_size.0, l.workgroup_size.1, 1]),
        )],
        bindings,
    }
}

/// Every layout the Rust side creates; render layouts of one file with the same bindings
/// (a post pass and the split fused kernel's first pass, both `wobble.wgsl`) are one, with
/// the entries of both.
fn declared_layouts() -> Vec<Declared> {
    let mut render: Vec<Declared> = Vec::new();
    for d in LAYOUTS.iter().map(declared_render) {
        match render.iter_mut().find(|r| r.file == d.file && r.bindings == d.bindings) {
            Some(r) => r.entries.extend(d.entries),
            None => render.push(d),
        }
    }
    render
        .into_iter()
        .chain(COMPUTE_LAYOUTS.iter().map(declared_compute))
        .collect()
}

/// Checks one module's reflection against the Rust layout `d`.
fn check_layout(d: &Declared, module: &naga::Module, info: &naga::valid::ModuleInfo, root_text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let reflected = naga_bindings(module);
    let naga_side: Vec<Binding> = reflected.iter().map(|(b, _)| b.clone()).collect();
    let mut rust_side = d.bindings.clone();
    rust_side.sort();
    if naga_side != rust_side {
        problems.push(format!(
            "bind group layout of shaders/{} differs from the Rust layout `{}` (≠ marks the differences):\n{}",
            d.file,
            d.name,
            table(&naga_side, &rust_side).trim_end()
        ));
    }
    // Entry points: each one the Rust side creates exists with its stage (and workgroup
    // size); each one the module has is created by the Rust side.
    let reflected_entries: Vec<String> = module
        .entry_points
        .iter()
        .map(|e| format!("{} ({:?}, workgroup {:?})", e.name, e.stage, e.workgroup_size))
        .collect();
    for (name, stage, wg) in &d.entries {
        match module.entry_points.iter().find(|e| e.name == *name) {
            None => problems.push(format!(
                "the Rust layout `{}` creates entry point {name} ({stage:?}), which shaders/{} lacks; the module has: {}",
                d.name,
                d.file,
                reflected_entries.join(", ")
            )),
            Some(e) if e.stage != *stage => problems.push(format!(
                "entry point {name}: naga says {:?}, the Rust layout `{}` uses it as {stage:?}",
                e.stage, d.name
            )),
            Some(e) => {
                if let Some(wg) = wg {
                    if e.workgroup_size != *wg {
                        problems.push(format!(
                            "entry point {name}: naga: @workgroup_size{:?}, Rust layout `{}`: {wg:?}",
                            e.workgroup_size, d.name
                        ));
                    }
                }
            }
        }
    }
    // Entry points defined in the module's own file (not the shared ones of the files it
    // includes, such as common.wgsl's vs_fullscreen) must each be used by the Rust side.
    let own: Vec<String> = crate::tidy::wgsl_functions(root_text)
        .into_iter()
        .filter(|(_, _, entry)| *entry)
        .map(|(n, _, _)| n)
        .collect();
    for e in &module.entry_points {
        if own.contains(&e.name) && !d.entries.iter().any(|(n, _, _)| *n == e.name) {
            problems.push(format!(
                "shaders/{} has entry point {} ({:?}) that the Rust layout `{}` never creates a pipeline for",
                d.file, e.name, e.stage, d.name
            ));
        }
    }
    // Visibility: every binding an entry point uses is visible to its stage.
    for (i, e) in module.entry_points.iter().enumerate() {
        let fi = info.get_entry_point(i);
        for (b, h) in &reflected {
            if fi[*h].is_empty() {
                continue;
            }
            if !visible_to(&b.kind, d.compute, e.stage) {
                problems.push(format!(
                    "entry point {} ({:?}) uses binding {}/{} `{}` ({}), which the Rust layout `{}` makes visible to {} only",
                    e.name,
                    e.stage,
                    b.group,
                    b.binding,
                    b.name,
                    b.kind,
                    d.name,
                    if d.compute {
                        "compute"
                    } else if b.kind.starts_with("uniform") {
                        "vertex + fragment"
                    } else {
                        "fragment"
                    }
                ));
            }
        }
    }
    problems
}

/// Runs every check on the shaders in `shader_dir`, with the tree at `root` for the parity
/// checks.
pub fn run(root: &Path, shader_dir: &Path) -> Report {
    let mut report = Report::default();
    let shown = crate::paths::display(shader_dir);
    let files = wgsl_files(shader_dir);
    if files.is_empty() {
        report.checks.push(CheckResult {
            name: format!("naga {shown}"),
            summary: String::new(),
            problems: vec![format!("no .wgsl files in {shown}")],
        });
        return report;
    }
    let modules = module_files(shader_dir);
    let caps = capability_sets();
    let mut parsed = Vec::new();
    for f in &modules {
        let res = validate_file(shader_dir, f);
        let (summary, problems) = match &res {
            Ok((m, _)) => (
                format!(
                    "{} entry point(s) [{}], {} binding(s), capabilities {}",
                    m.entry_points.len(),
                    m.entry_points
                        .iter()
                        .map(|e| e.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    m.global_variables.iter().filter(|(_, g)| g.binding.is_some()).count(),
                    caps.iter()
                        .map(|(_, c)| format!("{c:?}"))
                        .collect::<Vec<_>>()
                        .join(" / ")
                ),
                vec![],
            ),
            Err(p) => (String::new(), p.clone()),
        };
        report.checks.push(CheckResult {
            name: format!("naga shaders/{f}"),
            summary,
            problems,
        });
        if let Ok(m) = res {
            parsed.push((f.clone(), m));
        }
    }

    // Reflection against the Rust layouts, and the module ↔ layout correspondence.
    let declared = declared_layouts();
    for d in &declared {
        let name = format!("layout {} ({})", d.name, d.file);
        let problems = if !files.iter().any(|f| f == d.file) {
            vec![format!(
                "the Rust layout `{}` names shaders/{}, which does not exist",
                d.name, d.file
            )]
        } else {
            match parsed.iter().find(|(f, _)| f == d.file) {
                Some((_, (m, info))) => {
                    let text = std::fs::read_to_string(shader_dir.join(d.file)).unwrap_or_default();
                    check_layout(d, m, info, &text)
                }
                None => vec![format!("shaders/{} did not validate (see above)", d.file)],
            }
        };
        let summary = format!(
            "{} binding(s), entry points {}",
            d.bindings.len(),
            d.entries.iter().map(|e| e.0).collect::<Vec<_>>().join(", ")
        );
        report.checks.push(CheckResult {
            name,
            summary,
            problems,
        });
    }
    let orphans: Vec<String> = modules
        .iter()
        .filter(|m| !declared.iter().any(|d| d.file == m.as_str()))
        .map(|m| format!("shaders/{m} is a module (no file includes it) but no Rust layout creates it"))
        .collect();
    report.checks.push(CheckResult {
        name: "modules ↔ layouts".to_string(),
        summary: format!("{} module(s), {} layout(s)", modules.len(), declared.len()),
        problems: orphans,
    });

    // Parity: the tidy checks, reused.
    for check in ["pass-parity", "wgsl-duplicate-fn"] {
        report.checks.push(CheckResult {
            name: format!("tidy {check}"),
            summary: "ok".to_string(),
            problems: crate::tidy::check(root, check),
        });
    }
    report
}

/// `shaders/` of the tree at `root`.
pub fn default_shader_dir(root: &Path) -> PathBuf {
    root.join("shaders")
}

/// Prints a report as `cargo xtask validate` does (problems to stdout, indented).
pub fn print(report: &Report) {
    for c in &report.checks {
        if c.problems.is_empty() {
            println!("validate {}: ok ({})", c.name, c.summary);
        } else {
            for p in &c.problems {
                println!("validate {}: FAIL {}", c.name, p.trim_end().replace('\n', "\n    "));
            }
        }
    }
    println!("validate: {} passed, {} failed", report.passed(), report.failed());
}
