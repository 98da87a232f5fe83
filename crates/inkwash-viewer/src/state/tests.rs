//! Tests of the UI state and of the invalidation prediction (`registry::plan`).

use super::*;
use inkwash_gpu::graph::PASS_DEPENDENCIES;

fn inputs(params: Params) -> FrameInputs {
    FrameInputs {
        params,
        camera: 7,
        mesh: 11,
        size: (320, 240),
        fused: false,
    }
}

/// A visible change of one parameter: a number or a vector's first component up by 0.1, a
/// switch flipped; the style, the pigment space, the seed and the four cel scales by hand.
fn perturb(key: ParamKey, p: &mut Params) {
    use inkwash_math::params::{ParamMut, PigmentSpace};
    match key {
        ParamKey::Style => {
            p.style = match p.style {
                Style::Ink => Style::Watercolour,
                Style::Watercolour => Style::Ink,
            }
        }
        ParamKey::PigmentSpace => {
            p.pigment_space = match p.pigment_space {
                PigmentSpace::Screen => PigmentSpace::Object,
                PigmentSpace::Object => PigmentSpace::Screen,
            }
        }
        ParamKey::Seed => p.seed += 1,
        ParamKey::CelScales => p.cel_scales[2] += 0.05,
        _ => match key.value_mut(p) {
            ParamMut::F32(v) => *v += 0.1,
            // Towards the middle: the paper colour's default, 1, is its upper clamp.
            ParamMut::Vec3(v) => v[0] += if v[0] >= 0.5 { -0.1 } else { 0.1 },
            ParamMut::Bool(v) => *v = !*v,
            ParamMut::Other => panic!("{key:?}: no generic perturbation"),
        },
    }
}

/// The steps that run in the first frame of `p`: the geometry and every post pass that is
/// not its identity, in order.
fn chain(p: Params) -> Vec<&'static str> {
    plan(&inputs(p), None).ran
}

/// The post passes that are their identity under `p`.
fn identities(p: &Params) -> Vec<&'static str> {
    let post = inkwash_math::post::PostParams::<f32>::new(p);
    inkwash_math::registry::post_passes()
        .filter(|pass| pass.is_identity(&post))
        .map(|pass| pass.name)
        .collect()
}

#[test]
fn paper_strength_reruns_only_the_paper_pass() {
    let mut ui = UiState::new(Params::default());
    let before = inputs(ui.effective());
    ui.params.paper_strength = 0.8;
    let after = inputs(ui.effective());
    assert_eq!(changed_inputs(&before, &after), vec!["paper_strength"]);
    let inv = plan(&after, Some(&before));
    assert_eq!(inv.ran, vec!["paper"]);
    let c = chain(ui.effective());
    assert_eq!(inv.reused, c[..c.len() - 1].to_vec());
    assert_eq!(inv.skipped, identities(&ui.effective()));
    // Nothing changed: everything is reused.
    let same = plan(&after, Some(&after));
    assert!(same.ran.is_empty(), "{same:?}");
    // First frame: everything runs.
    assert_eq!(plan(&after, None).ran, c);
    assert_eq!(c.last(), Some(&"paper"));
}

/// Each parameter reruns exactly the passes that read it (as the GPU's dependency table
/// says) and every pass downstream of those; the passes upstream are reused.
#[test]
fn every_parameter_maps_to_the_graph_dependency_table() {
    for style in [Style::Watercolour, Style::Ink] {
        for key in ParamKey::ALL {
            let base = Params::for_style(style);
            let mut changed = base;
            perturb(*key, &mut changed);
            let (a, b) = (inputs(base), inputs(changed));
            let names = changed_inputs(&a, &b);
            assert_eq!(names, vec![key.graph_input()], "{key:?}");
            let c = chain(changed);
            let first = c
                .iter()
                .position(|pass| {
                    let deps = PASS_DEPENDENCIES.iter().find(|(p, _)| p == pass).unwrap().1;
                    names.iter().any(|n| deps.contains(n))
                })
                .unwrap_or_else(|| panic!("{key:?} ({names:?}) is read by no pass"));
            // A parameter that moves the painted region's margin (the wobble's reach, the
            // radius of a pass that paints onto the paper) changes what every post step
            // reads: the whole post chain reruns.
            let margin = |p: &Params| {
                let q = inkwash_math::post::PostParams::<f32>::new(p);
                let spread = inkwash_math::registry::spread_px(&q);
                inkwash_math::registry::painted_margin(spread, q.wobble.abs(), a.size.0, a.size.1)
            };
            let first = if margin(&base) != margin(&changed) {
                c.iter().position(|pass| *pass != "geometry").unwrap()
            } else {
                first
            };
            let inv = plan(&b, Some(&a));
            assert_eq!(inv.ran, c[first..].to_vec(), "{style:?} {key:?}");
            assert_eq!(inv.reused, c[..first].to_vec(), "{style:?} {key:?}");
        }
    }
    // The camera, the mesh and the size are geometry inputs: everything reruns.
    let a = inputs(Params::default());
    for b in [
        FrameInputs { camera: 8, ..a },
        FrameInputs { mesh: 12, ..a },
        FrameInputs { size: (321, 240), ..a },
    ] {
        assert_eq!(plan(&b, Some(&a)).ran, chain(a.params));
    }
}

#[test]
fn disabled_effects_are_identity_and_skipped() {
    // On white paper, so that the paper lighting is all the paper pass does (the paper
    // colour is a colour, not a switch).
    let mut ui = UiState::new(Params {
        paper_color: [1.0; 3],
        ..Params::default()
    });
    let before = inputs(ui.effective());
    ui.set_enabled(Effect(ParamKey::PaperStrength), false);
    let p = ui.effective();
    assert_eq!(p.paper_strength, 0.0);
    assert_eq!(
        ui.params.paper_strength,
        Params::default().paper_strength,
        "the slider keeps its value"
    );
    let inv = plan(&inputs(p), Some(&before));
    assert!(inv.skipped.contains(&"paper"));
    assert_eq!(inv.skipped, identities(&p));
    assert!(inv.ran.is_empty(), "{inv:?}");

    // Switching pigment off skips pigment and reruns paper (its input changed).
    let before = inputs(ui.effective());
    ui.set_enabled(Effect(ParamKey::PaperStrength), true);
    ui.set_enabled(Effect(ParamKey::TurbulenceBeta), false);
    ui.set_enabled(Effect(ParamKey::DispersionBeta), false);
    let inv = plan(&inputs(ui.effective()), Some(&before));
    assert!(inv.skipped.contains(&"pigment") && !inv.skipped.contains(&"paper"));
    assert_eq!(inv.skipped, identities(&ui.effective()));
    assert_eq!(inv.ran, vec!["paper"]);

    // Every effect off: the identity values the frame graph skips.
    for e in Effect::all() {
        ui.set_enabled(e, false);
    }
    let p = ui.effective();
    assert_eq!(p, Params::default().with_identity_post());
    let inv = plan(&inputs(p), None);
    let every: Vec<&str> = inkwash_math::registry::post_passes().map(|p| p.name).collect();
    assert_eq!(inv.skipped, every);
    assert_eq!(inv.ran, vec!["geometry"]);
    // Changing a disabled effect's slider changes nothing.
    let before = inputs(ui.effective());
    ui.params.edge_density = 3.0;
    assert_eq!(plan(&inputs(ui.effective()), Some(&before)).ran, Vec::<&str>::new());

    // Fused: one pass for the whole chain.
    let mut f = inputs(Params::default());
    f.fused = true;
    let mut g = f;
    g.params.paper_strength = 0.9;
    assert_eq!(plan(&g, Some(&f)).ran, vec!["fused"]);
    // Reused: the geometry and the passes before the kernel that the defaults run.
    let post = inkwash_math::post::PostParams::<f32>::new(&f.params);
    let before_kernel = inkwash_math::registry::around_fused().0;
    let mut reused = vec!["geometry"];
    reused.extend(before_kernel.iter().filter(|q| !q.is_identity(&post)).map(|q| q.name));
    assert_eq!(plan(&g, Some(&f)).reused, reused);
}

#[test]
fn new_state_switches_off_identity_effects() {
    let p = Params {
        wobble: 0.0,
        edge_density: 1.0,
        ..Params::default()
    };
    let ui = UiState::new(p);
    assert!(!ui.is_enabled(Effect(ParamKey::Wobble)) && !ui.is_enabled(Effect(ParamKey::EdgeDensity)));
    assert!(ui.is_enabled(Effect(ParamKey::PaperStrength)));
    assert_eq!(ui.effective(), p);
    // The sliders sit at the defaults, ready to be switched on.
    assert_eq!(ui.params.wobble, Params::default().wobble);
    let mut on = ui.clone();
    on.set_enabled(Effect(ParamKey::Wobble), true);
    assert_eq!(on.effective().wobble, Params::default().wobble);
}

#[test]
fn reset_and_style_switch() {
    let mut ui = UiState::new(Params::default());
    ui.params.edge_density = 3.0;
    ui.params.color = [1.0, 0.0, 0.0];
    ui.set_enabled(Effect(ParamKey::PaperStrength), false);
    assert!(ui.is_modified(ParamKey::EdgeDensity));
    assert!(ui.is_modified(ParamKey::PaperStrength));
    assert!(!ui.is_modified(ParamKey::Wobble));
    ui.reset(ParamKey::EdgeDensity);
    ui.reset(ParamKey::PaperStrength);
    assert!(!ui.is_modified(ParamKey::EdgeDensity));
    assert!(ui.is_enabled(Effect(ParamKey::PaperStrength)));

    // To ink: untouched parameters take the ink defaults, the user's colour stays.
    ui.set_style(Style::Ink);
    let ink = Params::for_style(Style::Ink);
    assert_eq!(ui.params.style, Style::Ink);
    assert_eq!(ui.params.color, [1.0, 0.0, 0.0]);
    assert_eq!(ui.params.edge_density, ink.edge_density);
    assert_eq!(ui.params.dispersion_beta, ink.dispersion_beta);
    assert_eq!(ui.defaults(), ink);
    ui.reset(ParamKey::Color);
    assert_eq!(ui.effective(), ink);
    ui.set_style(Style::Watercolour);
    assert_eq!(ui.effective(), Params::default());
    ui.params.seed = 9;
    ui.reset_all();
    assert_eq!(ui, UiState::new(Params::default()));
}

#[test]
fn every_key_has_a_tooltip_and_copies() {
    let a = Params::for_style(Style::Ink);
    for key in ParamKey::ALL {
        assert!(key.tooltip().len() > 40, "{key:?}");
        let mut b = Params::default();
        perturb(*key, &mut b);
        assert!(key.differs(&b, &Params::default()), "{key:?}");
        let mut c = b;
        key.copy(&Params::default(), &mut c);
        assert_eq!(c, Params::default(), "{key:?}");
        assert!(inkwash_math::params::Preset::KEYS.contains(&key.name()));
    }
    assert_eq!(ParamKey::ALL.len(), inkwash_math::params::Preset::KEYS.len());
    let _ = a;
}

/// The material overrides: switching one on takes the current value, editing it changes only
/// that key of that material, switching it off forgets it (and an empty table goes); the
/// direction of a mesh is the engine's (`direct_mesh`) for the tables of the materials the
/// mesh has, a table for another material directing nothing.
#[test]
fn material_overrides_edit_and_direct_like_the_engine() {
    use inkwash_math::params::Preset;
    let mesh = inkwash_scene::still_life();
    let mut ui = UiState::new(Params::default());
    assert_eq!(ui.directed(&mesh), crate::state::Direction::default());
    ui.set_material_override("apple", ParamKey::Bleeding, true);
    assert!(ui.material_override("apple", ParamKey::Bleeding));
    assert!(!ui.material_override("ring", ParamKey::Bleeding));
    assert_eq!(ui.materials["apple"].bleeding, Some(ui.effective().bleeding));
    let mut p = ui.material_params("apple");
    p.bleeding = 6.0;
    p.wobble = 0.02; // not overridden: not kept
    ui.set_material_params("apple", &p);
    assert_eq!(ui.materials["apple"].bleeding, Some(6.0));
    assert_eq!(ui.materials["apple"].wobble, None);
    ui.materials.insert(
        "elsewhere".into(),
        Preset {
            granulation: Some(2.0),
            ..Preset::default()
        },
    );
    let d = ui.directed(&mesh);
    let tables = std::collections::BTreeMap::from([("apple".to_string(), ui.materials["apple"].clone())]);
    let (control, directions) = inkwash_engine::pipeline::direct_mesh(&mesh, &tables).unwrap();
    assert_eq!(d.control, control);
    assert_eq!(
        d.materials,
        inkwash_engine::pipeline::material_params(&directions, &ui.effective())
    );
    assert_eq!(d.materials.len(), 1);
    assert_eq!(d.materials[0].bleeding, 6.0);
    assert!(d.control.contains(&1) && d.control.contains(&0));
    ui.set_material_override("apple", ParamKey::Bleeding, false);
    assert!(!ui.materials.contains_key("apple"));
    ui.materials.remove("elsewhere");
    assert_eq!(ui.directed(&mesh), crate::state::Direction::default());
}
