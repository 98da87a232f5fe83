use super::*;
use crate::params::Style;

#[test]
fn names_are_unique_and_bits_distinct_powers_of_two() {
    for (i, a) in PASSES.iter().enumerate() {
        for b in &PASSES[i + 1..] {
            assert_ne!(a.name, b.name);
            assert_eq!(a.enable_bit & b.enable_bit, 0, "{} and {}", a.name, b.name);
        }
        assert!(a.enable_bit == 0 || a.enable_bit.is_power_of_two(), "{}", a.name);
    }
    assert_eq!(PASSES.iter().filter(|p| !p.is_post()).count(), 1, "one geometry pass");
}

#[test]
fn fused_passes_are_contiguous_and_read_only_earlier_fused_or_outside_images() {
    let post: Vec<&Pass> = post_passes().collect();
    let first = post.iter().position(|p| p.fused).expect("a fused kernel");
    let last = post.iter().rposition(|p| p.fused).unwrap();
    assert!(
        post[first..=last].iter().all(|p| p.fused),
        "the fused kernel's passes must be contiguous in PASSES"
    );
    const { assert!(!GEOMETRY.fused) };
    // The blank paper outside the painted region is the paper pass's lighting of white:
    // it is the only pass whose outside is not white.
    for p in post_passes() {
        assert_eq!(p.keeps_white, p.name != PAPER.name, "{}", p.name);
    }
}

#[test]
fn inputs_name_earlier_passes() {
    for (i, p) in PASSES.iter().enumerate() {
        for input in p.inputs {
            let j = PASSES.iter().position(|q| q.name == *input);
            assert!(
                j.is_some_and(|j| j < i),
                "{}: input {input} is not an earlier pass",
                p.name
            );
        }
    }
}

#[test]
fn reads_are_parameters_or_frame_inputs() {
    const FRAME_INPUTS: &[&str] = &["camera", "mesh", "size", "cull_back_faces", "textures"];
    for p in PASSES {
        for r in p.reads {
            assert!(
                ParamKey::from_name(r).is_some() || FRAME_INPUTS.contains(r),
                "{}: reads {r}, which is neither a parameter nor a frame input",
                p.name
            );
        }
    }
    // Every parameter feeds some pass (the seed through the textures).
    for key in ParamKey::ALL {
        let fed = readers_of(key.name()).count() + usize::from(*key == ParamKey::Seed);
        assert!(fed > 0, "parameter {} feeds no pass", key.name());
    }
}

#[test]
fn identity_parameters_make_every_post_pass_the_identity() {
    for style in [Style::Watercolour, Style::Ink] {
        let defaults = PostParams::<f32>::new(&Params::for_style(style));
        assert_eq!(
            enabled_bits(&defaults) & fused_bits(),
            fused_bits(),
            "{style:?} defaults enable every pass of the thesis (the fused kernel's)"
        );
        let identity = PostParams::<f32>::new(&Params::for_style(style).with_identity_post());
        assert_eq!(enabled_bits(&identity), 0);
    }
}

#[test]
fn every_read_has_key_words() {
    let p = Params::default();
    let post = PostParams::<f32>::new(&p);
    for pass in PASSES {
        for read in pass.reads {
            let known = dependency_words(read, &p, &post, &FrameWords::default(), &mut Vec::new());
            assert!(known, "{}: dependency_words has no value for {read}", pass.name);
        }
    }
}

fn inputs(params: Params) -> FrameInputs {
    FrameInputs {
        params,
        camera: 7,
        mesh: 11,
        size: (320, 240),
        fused: false,
    }
}

#[test]
fn plan_reruns_what_reads_a_change_and_what_is_downstream() {
    let post = PostParams::<f32>::new(&Params::default());
    let chain: Vec<&str> = PASSES
        .iter()
        .filter(|p| !p.is_identity(&post))
        .map(|p| p.name)
        .collect();
    let a = inputs(Params::default());
    assert_eq!(plan(&a, None).ran, chain, "first frame: everything runs");
    assert_eq!(plan(&a, Some(&a)).reused, chain, "nothing changed: everything reused");
    let mut b = a;
    b.params.paper_strength = 0.8;
    let p = plan(&b, Some(&a));
    assert_eq!(p.ran, vec!["paper"]);
    assert_eq!(p.reused, chain[..chain.len() - 1].to_vec());
    let mut c = a;
    c.params.edge_density = 1.0;
    let p = plan(&c, Some(&a));
    let skipped: Vec<&str> = post_passes()
        .filter(|q| q.name == "edge" || q.is_identity(&post))
        .map(|q| q.name)
        .collect();
    assert_eq!(p.skipped, skipped);
    assert_eq!(p.ran, vec!["pigment", "paper"], "downstream of the skipped edge pass");
    let (mut f, mut g) = (a, a);
    f.fused = true;
    g.fused = true;
    g.params.wobble = 0.01;
    // The wobble's reach grows the painted region, which every post step reads: the passes
    // before the kernel that the defaults run (the bleeding, the granulation) run again too.
    let mut rerun: Vec<&str> = around_fused()
        .0
        .iter()
        .filter(|q| !q.is_identity(&post))
        .map(|q| q.name)
        .collect();
    rerun.push("fused");
    assert_eq!(plan(&g, Some(&f)).ran, rerun);
}

#[test]
fn dump_names_are_unique() {
    let all: Vec<_> = PASSES
        .iter()
        .flat_map(|p| p.outputs.iter())
        .chain(OTHER_OUTPUTS)
        .collect();
    for (i, a) in all.iter().enumerate() {
        for b in &all[i + 1..] {
            assert!(a.0 != b.0 && a.1 != b.1, "{a:?} and {b:?}");
        }
    }
    assert_eq!(dump_name("geometry.depth"), Some("depth"));
    assert_eq!(dump_name("nonsense"), None);
}
