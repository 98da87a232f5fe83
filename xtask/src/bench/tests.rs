use super::*;

fn row(key: &str, t: f64, e: f64) -> Row {
    Row {
        key: key.into(),
        default: false,
        timing: TimingRow {
            passes: vec![("edge".into(), t)],
            post_ms: t,
            output_ms: 0.0,
            geometry_ms: 0.0,
            frame_ms: t,
            wall_ms: t,
            floor_ms: 1.0,
        },
        error: ErrorRow {
            max_lsb: e,
            max_unambiguous_lsb: e,
            ..Default::default()
        },
        pareto: false,
    }
}

#[test]
fn pareto_front_and_regressions() {
    let mut rows = vec![
        row("a", 2.0, 1.0),
        row("b", 3.0, 0.5),
        row("c", 3.0, 1.0),
        row("d", 1.0, 2.0),
    ];
    mark_pareto(&mut rows);
    let front: Vec<&str> = rows.iter().filter(|r| r.pareto).map(|r| r.key.as_str()).collect();
    assert_eq!(front, ["a", "b", "d"]);
    let report = |rows: Vec<Row>| Report {
        adapter: String::new(),
        quick: true,
        frames: 1,
        rows,
        effects: vec![],
        targets: vec![],
        resolution: vec![],
        triangles: vec![],
        peer: None,
        peer_skipped: Some("test".into()),
        viewer: None,
        blender: None,
        blender_skipped: Some("test".into()),
        regressions: vec![],
        baseline: None,
    };
    let old = report(vec![row("a", 2.0, 1.0)]);
    let new = report(vec![row("a", 2.3, 1.0)]);
    assert_eq!(regressions(&old, &new).len(), 1);
    let same = report(vec![row("a", 2.1, 1.0)]);
    assert!(regressions(&old, &same).is_empty());
}

/// The report writer on a made-up run (nothing is timed): a missed target says by how
/// much, a skipped peer says why, and both plots are written.
#[test]
fn report_shows_misses_and_skipped_peer() {
    let mut rows = vec![row("a", 4.5, 0.5), row("b", 6.0, 1.2)];
    rows[1].default = true;
    mark_pareto(&mut rows);
    let point = |x: f64, label: &str| ScalePoint {
        series: "multipass/rgba16float".into(),
        x,
        label: label.into(),
        frame_ms: x / 1e4,
        geometry_ms: x / 1e5,
        floor_ms: x / 2e5,
    };
    let r = Report {
        adapter: "test".into(),
        quick: true,
        frames: 1,
        rows,
        effects: vec![effects::EffectRow {
            pass: "dry_brush".into(),
            setting: "dry_brush = 0.5".into(),
            timing: row("e", 3.0, 0.0).timing,
            pass_ms: 1.5,
            error: ErrorRow::default(),
        }],
        targets: vec![
            Target::bounded("T1", "≤ 3× floor", "4.50×".into(), 4.5, 3.0),
            Target::bounded("T3", "≤ c + 10%", "25%".into(), 0.25, 0.35),
            Target::bounded(
                "T5a",
                "≥ 20×",
                "peer skipped: blender is not on the PATH".into(),
                f64::NAN,
                0.05,
            ),
        ],
        resolution: vec![point(512.0 * 512.0, "512×512"), point(1920.0 * 1080.0, "1920×1080")],
        triangles: vec![point(1e4, "10k"), point(1e5, "100k")],
        peer: None,
        peer_skipped: Some("OpenCV is missing".into()),
        viewer: None,
        blender: None,
        blender_skipped: Some("blender is not on the PATH".into()),
        regressions: vec![],
        baseline: None,
    };
    assert_eq!(r.targets[0].misses_by, Some(1.5));
    assert!(r.targets[1].met && r.targets[1].misses_by.is_none());
    // A figure that was not measured is not met, by no figure, and says so.
    assert!(!r.targets[2].met && r.targets[2].misses_by.is_none());
    assert!(
        r.targets[2].measured.ends_with("; **not measured**"),
        "{}",
        r.targets[2].measured
    );
    let dir = tempfile::tempdir().unwrap();
    write_report(&r, dir.path()).unwrap();
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("**misses by 1.50×**"), "{md}");
    assert!(md.contains("| **no** (1.50×) |"), "{md}");
    assert!(md.contains("peer skipped: OpenCV is missing"), "{md}");
    assert!(md.contains("Blender peer skipped: blender is not on the PATH"), "{md}");
    assert!(
        md.contains("| dry_brush | dry_brush = 0.5 | 1.5 | 1.50 | 3.00 | 1.0 |"),
        "{md}"
    );
    for png in ["time_vs_error.png", "scaling.png"] {
        assert!(std::fs::metadata(dir.path().join(png)).unwrap().len() > 1000, "{png}");
    }
    let back: Report = serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap()).unwrap();
    assert_eq!(back.targets[0].misses_by, Some(1.5));
}

/// Every effect, off over the thesis's chain, is switched on by the middle of its range (the
/// bench fails at run time otherwise), and none is forgotten: each is a ranged parameter.
#[test]
fn every_effect_off_by_default_is_switched_on() {
    let wc = effects::thesis_base(&Params::for_style(Style::Watercolour));
    let off = effects::off_by_default(&wc);
    for name in [
        "abstraction",
        "bleeding",
        "granulation",
        "dry_brush",
        "gaps_overlaps",
        "ink_diffusion",
        "paper_color",
    ] {
        assert!(
            off.iter().any(|(_, k)| k.name() == name),
            "{name} is not an effect off by default"
        );
    }
    for (pass, key) in off {
        let (on, setting) = effects::switched_on(key, &wc);
        assert!(!setting.is_empty(), "{}", key.name());
        let post = inkwash_math::post::PostParams::<f32>::new(&on);
        assert_eq!(post.at_identity(key.name()), Some(false), "{}: {setting}", key.name());
        assert!(!pass.is_identity(&post), "{}: {setting}", pass.name);
    }
}
