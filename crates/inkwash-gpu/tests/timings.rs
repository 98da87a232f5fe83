//! `--timings`: the JSON schema from real frames, skipped passes listed as skipped, the copy
//! floor measured in the same run. (No timed assertions: CI must not time anything.)

mod common;

use inkwash_gpu::{GpuRenderer, RenderOptions, Variant};
use inkwash_math::Params;

#[test]
fn timings_follow_the_schema_and_list_skipped_passes() {
    let Some(ctx) = inkwash_gpu::test_context("timings_follow_the_schema_and_list_skipped_passes") else {
        return;
    };
    let mesh = common::teapot_mesh();
    let (w, h) = (128, 96);
    let raster = common::camera(&mesh, w, h, true);
    for variant in Variant::ALL {
        let mut r = GpuRenderer::new(
            &ctx,
            RenderOptions {
                variant,
                measure_copy_floor: true,
                ..Default::default()
            },
        )
        .unwrap();
        let params = Params {
            wobble: 0.0,
            ..Params::default()
        };
        let textures = inkwash_math::texture::ProceduralTextures::tile(params.seed);
        for _ in 0..3 {
            r.render(common::triangles(&mesh), &raster, &params, &textures).unwrap();
        }
        let t = r.timings();
        let v: serde_json::Value = serde_json::from_str(&t.to_json()).unwrap();
        assert_eq!(v["adapter"]["name"], ctx.adapter_report().name.as_str());
        assert_eq!(v["adapter"]["backend"], ctx.adapter_report().backend.as_str());
        assert!(v["adapter"]["device_type"].is_string());
        assert_eq!(
            (v["width"].as_u64(), v["height"].as_u64(), v["frames"].as_u64()),
            (Some(128), Some(96), Some(3))
        );
        assert_eq!(v["variant"], variant.name());
        assert!(v["frame_median_ms"].as_f64().unwrap() > 0.0);
        assert!(v["copy_floor_median_ms"].as_f64().unwrap() > 0.0);
        assert!(v["copy_floor_format_median_ms"].as_f64().unwrap() > 0.0);
        // Every step after geometry: in each frame less than the frame, so in the median too
        // (an order statistic keeps a pointwise bound).
        let post = v["post_median_ms"].as_f64().unwrap();
        assert!(post > 0.0 && post <= v["frame_median_ms"].as_f64().unwrap(), "{post}");
        assert!(
            v["phases"].is_null(),
            "the renderer leaves the process's phases to the CLI"
        );
        let phases = r.phases();
        assert!(phases.pipelines_ms > 0.0 && phases.frames_ms > 0.0 && phases.copy_floor_ms > 0.0);
        // The painted region: its rectangle inside the frame (at 128×96 the framed teapot's
        // 32-px tiles, grown by the margin, reach every tile).
        let region = &v["painted_region"];
        let rect: Vec<u64> = region["rect"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        assert!(
            rect[0] < rect[2] && rect[2] <= 128 && rect[1] < rect[3] && rect[3] <= 96,
            "{rect:?}"
        );
        // Its tiles, whole or cut by the frame's edge, hold `fraction` of the frame: no more
        // than the rectangle, no more than the tiles' full area.
        let fraction = region["fraction"].as_f64().unwrap();
        let tiles = region["tiles"].as_u64().unwrap();
        let tile = region["tile_size"].as_u64().unwrap();
        assert_eq!(tile, u64::from(inkwash_math::raster::TILE));
        assert!(tiles > 0);
        let rect_area = ((rect[2] - rect[0]) * (rect[3] - rect[1])) as f64;
        assert!(fraction * 128.0 * 96.0 <= rect_area, "{fraction} {rect:?}");
        assert!(
            fraction * 128.0 * 96.0 <= (tiles * tile * tile) as f64,
            "{fraction} {tiles}"
        );
        assert!(fraction > 0.0 && fraction <= 1.0, "{fraction}");
        let passes = v["passes"].as_array().unwrap();
        for p in passes {
            for key in ["name", "median_ms", "min_ms", "max_ms", "runs", "skipped"] {
                assert!(!p[key].is_null(), "{key} missing in {p}");
            }
            assert!(p["min_ms"].as_f64() <= p["median_ms"].as_f64() && p["median_ms"].as_f64() <= p["max_ms"].as_f64());
        }
        let get = |n: &str| passes.iter().find(|p| p["name"] == n).cloned();
        assert_eq!(get("geometry").unwrap()["runs"], 3);
        match variant {
            Variant::Multipass => {
                let wob = get("wobble").expect("a skipped pass is listed");
                assert_eq!((wob["skipped"].as_bool(), wob["runs"].as_u64()), (Some(true), Some(0)));
                for n in ["edge", "pigment", "paper", "output"] {
                    let p = get(n).unwrap();
                    assert_eq!(
                        (p["skipped"].as_bool(), p["runs"].as_u64()),
                        (Some(false), Some(3)),
                        "{n}"
                    );
                }
            }
            Variant::Fused => assert_eq!(get("fused").unwrap()["runs"], 3),
        }
        eprintln!("{}", t.to_json());
    }
}
