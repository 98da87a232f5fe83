//! The mutation tool's contract: which edits it makes (and where it makes none), that a
//! mutant runs in a temporary copy (the tree's shaders/ is byte-for-byte unchanged after a
//! run), and the verdicts: a semantic bug is killed by the prop suite, a mutant that does
//! not compile is "killed by validate", counted separately.

use xtask::mutate::{self, Operator, Verdict};

const SNIPPET: &str = "// a + b in a comment: not mutated\n\
@group(0) @binding(1) var input: texture_2d<f32>;\n\
var<private> n: array<array<f32, 3>, 3>;\n\
fn f(a: f32, b: f32) -> vec2<f32> {\n\
    let c = clamp01(a * b + 0.5);\n\
    if a > b && a <= 2.0 {\n\
        return vec2<f32>(c, -1.0);\n\
    }\n\
    return vec2<f32>(max_(a, b), 3u == 3u);\n\
}\n";

#[test]
fn mutants_are_the_listed_edits_outside_comments_attributes_and_types() {
    let ms = mutate::mutants_of("x.wgsl", SNIPPET);
    let d: Vec<String> = ms
        .iter()
        .map(|m| format!("{} {} {}", m.op.name(), m.original, m.replacement))
        .collect();
    for want in [
        "arith * /",
        "arith + -",
        "literal 0.5 0.5005",
        "compare > <",
        "boundary > >=",
        "compare <= >=",
        "boundary <= <",
        "literal 2.0 2.002",
        "literal 1.0 1.001",
        "compare == !=",
        "literal 3u 4u",
    ] {
        assert!(d.contains(&want.to_string()), "missing {want:?} in {d:#?}");
    }
    // Unary minus is not an operator flip; attributes and type brackets are left alone.
    assert!(!ms.iter().any(|m| m.line == 1), "comment mutated: {d:#?}");
    assert!(
        !ms.iter().any(|m| m.line == 2),
        "attribute or binding type mutated: {d:#?}"
    );
    assert!(!ms.iter().any(|m| m.line == 3), "array type mutated: {d:#?}");
    assert!(
        !ms.iter().any(|m| m.original == "-" && m.op == Operator::Arith),
        "{d:#?}"
    );
    // Clamps dropped: clamp01(x) → (x), max_(a, b) → (a).
    let clamps: Vec<&mutate::Mutant> = ms.iter().filter(|m| m.op == Operator::Clamp).collect();
    assert_eq!(clamps.len(), 2, "{d:#?}");
    assert_eq!(clamps[0].replacement, "(a * b + 0.5)");
    assert_eq!(clamps[1].replacement, "(a)");
    assert!(
        ms.iter().all(|m| m.function == "f"),
        "{:?}",
        ms.iter().map(|m| &m.function).collect::<Vec<_>>()
    );
    // Applying edits exactly the range.
    let m = ms
        .iter()
        .find(|m| m.op == Operator::Arith && m.original == "*")
        .unwrap();
    assert!(m.apply(SNIPPET).contains("clamp01(a / b + 0.5)"));
}

#[test]
fn every_shader_has_mutants_of_every_kind() {
    let all = mutate::mutants(&xtask::paths::root().join("shaders")).unwrap();
    for op in [
        Operator::Arith,
        Operator::Compare,
        Operator::Boundary,
        Operator::Literal,
        Operator::Clamp,
    ] {
        assert!(all.iter().any(|m| m.op == op), "no {} mutant", op.name());
    }
    assert!(all.len() > 100, "{} mutants", all.len());
}

fn hash_shaders() -> Vec<(String, u64)> {
    let dir = xtask::paths::root().join("shaders");
    xtask::validate::wgsl_files(&dir)
        .into_iter()
        .map(|f| {
            let b = std::fs::read(dir.join(&f)).unwrap();
            (f, inkwash_math::texture::fnv1a64(&b))
        })
        .collect()
}

/// Two mutants of darken: a sign flip (killed by prop) and one that does not compile (killed
/// by validate); the tree is untouched afterwards.
#[test]
fn verdicts_and_the_tree_is_never_mutated() {
    if xtask::prop::context(xtask::gpu::required()).expect("context").is_none() {
        return;
    }
    let before = hash_shaders();
    let opts = mutate::Options {
        cases: 32,
        goldens: false,
        verbose: true,
        ..mutate::Options::default()
    };
    let all = mutate::mutants(&opts.shaders).unwrap();
    let flip = all
        .iter()
        .find(|m| m.file == "common.wgsl" && m.function == "darken" && m.op == Operator::Arith && m.original == "-")
        .expect("darken has a subtraction")
        .clone();
    let mut broken = flip.clone();
    broken.replacement = "- -".to_string(); // `a - - b` is valid; make it a syntax error:
    broken.replacement = "-)".to_string();
    let report = mutate::run_mutants(&opts, vec![flip, broken]).unwrap();
    assert_eq!(hash_shaders(), before, "shaders/ changed during a mutation run");
    eprintln!("{}", report.summary());
    assert!(
        matches!(report.results[0].verdict, Verdict::KilledByProp(_)),
        "{:?}",
        report.results[0].verdict
    );
    assert!(
        matches!(report.results[1].verdict, Verdict::KilledByValidate(_)),
        "{:?}",
        report.results[1].verdict
    );
    assert_eq!(report.killed_by_validate(), 1);
    assert_eq!(report.killed_by_tests(), 1);
    assert!(
        report.summary().contains("mutation score: 100.0%"),
        "{}",
        report.summary()
    );
}

/// The equivalent-mutant table matches the mutated token, not just the line: on
/// `n[dy + 1][dx + 1] = … i32(pix.x) + dx …` only the neighbourhood offsets are excused, and
/// a killable edit next to an excused one (`r2 >= m` → `<=`) is not.
#[test]
fn equivalents_match_the_mutated_token() {
    let all = mutate::mutants(&xtask::paths::root().join("shaders")).unwrap();
    let find = |file: &str, func: &str, line_has: &str, orig: &str, repl: &str| -> Vec<&mutate::Mutant> {
        all.iter()
            .filter(|m| {
                m.file == file
                    && m.function == func
                    && m.source_line.contains(line_has)
                    && m.original == orig
                    && m.replacement == repl
            })
            .collect()
    };
    let known = |m: &mutate::Mutant| mutate::known_survivor(m).map(|e| e.kind);
    // The mirrored neighbourhood reads are explained but not equivalent (equal only within
    // rounding): known survivors, which count against the score.
    let loads = find("edge.lib.wgsl", "edge_pixel", "i32(pix.x) + dx", "+", "-");
    assert_eq!(loads.len(), 2, "{loads:?}");
    assert!(loads.iter().all(|m| known(m) == Some(mutate::Kind::Survivor)));
    assert!(loads.iter().all(|m| mutate::equivalence(m).is_none()));
    let index = find("fused.wgsl", "fs_after_input", "n[dy + 1][dx + 1]", "+", "-");
    assert!(index.len() >= 3, "{index:?}");
    let excused = index.iter().filter(|m| known(m).is_some()).count();
    assert_eq!(excused, 2, "only the two load offsets are explained: {index:?}");
    for m in find("common.wgsl", "repeat_texel", "r2 >= m", ">=", "<=") {
        assert!(known(m).is_none(), "{}", m.describe());
    }
    // repeat_texel's fix-ups are reachable under Vulkan's 2.5-ULP division: device-dependent,
    // so survivors, not equivalent.
    for m in find("common.wgsl", "repeat_texel", "r2 >= m", ">=", ">") {
        assert_eq!(known(m), Some(mutate::Kind::Survivor), "{}", m.describe());
    }
    // A proven one: the gaps radius clamp.
    let radius = find(
        "gaps_overlaps.wgsl",
        "<global>",
        "GAPS_OVERLAPS_MAX_RADIUS",
        "8.0",
        "8.008",
    );
    assert!(!radius.is_empty() && radius.iter().all(|m| mutate::equivalence(m).is_some()));
    // Every entry's reason is one line.
    for e in mutate::EQUIVALENT {
        assert!(!e.why.contains('\n') && !e.why.is_empty());
    }
}

/// With the goldens on, they judge every mutant that compiles, prop's kills too, and the
/// report counts what they catch alone: darken's sign flip changes every painted pixel, so
/// both prop and a golden kill it.
#[test]
fn the_goldens_alone_are_counted() {
    if xtask::prop::context(xtask::gpu::required()).expect("context").is_none() {
        return;
    }
    let opts = mutate::Options {
        cases: 16,
        goldens: true,
        verbose: true,
        ..mutate::Options::default()
    };
    let flip = mutate::mutants(&opts.shaders)
        .unwrap()
        .into_iter()
        .find(|m| m.file == "common.wgsl" && m.function == "darken" && m.op == Operator::Arith && m.original == "-")
        .expect("darken has a subtraction");
    let report = mutate::run_mutants(&opts, vec![flip]).unwrap();
    let j = &report.results[0];
    assert!(matches!(j.verdict, Verdict::KilledByProp(_)), "{:?}", j.verdict);
    assert!(j.golden.is_some(), "no golden caught darken's sign flip");
    assert_eq!(report.prop_kills_the_goldens_catch(), 1);
    assert!(
        report
            .summary()
            .contains("the goldens alone:   1 (1 of the 1 prop kills, 100%"),
        "{}",
        report.summary()
    );
}
