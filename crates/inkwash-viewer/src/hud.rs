//! The HUD's text: frames per second and, per pass, its time from the timestamp queries, or
//! whether it was skipped (identity) or its cached output reused.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use inkwash_gpu::{FrameReport, Timings};

/// What happened to one pass in the last painted frame.
#[derive(Clone, Debug, PartialEq)]
pub enum PassStatus {
    /// It ran and took this many milliseconds.
    Ran(f64),
    /// Its parameters make it the identity: not run.
    Skipped,
    /// Its inputs did not change: its cached output was reused.
    Cached,
}

impl std::fmt::Display for PassStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PassStatus::Ran(ms) => write!(f, "{ms:7.2} ms"),
            PassStatus::Skipped => f.write_str("  skipped"),
            PassStatus::Cached => f.write_str("   cached"),
        }
    }
}

/// The passes in display order.
/// The HUD's rows after the registered passes: the fused chain, the blank paper and the
/// 8-bit output (frame steps that are not passes of `inkwash_math::registry::PASSES`).
const AFTER_PASSES: [&str; 3] = ["fused", "blank_paper", "output"];

/// The HUD's row order: every pass of the registry, then [`AFTER_PASSES`].
fn order() -> impl Iterator<Item = &'static str> {
    inkwash_math::registry::PASSES
        .iter()
        .map(|p| p.name)
        .chain(AFTER_PASSES)
}
/// One line per pass that took part in the frame: `(name, status)`.
pub fn pass_lines(timings: &Timings, report: &FrameReport) -> Vec<(&'static str, PassStatus)> {
    order()
        .filter_map(|name| {
            let status = if report.skipped.contains(&name) {
                PassStatus::Skipped
            } else if report.ran.contains(&name) {
                PassStatus::Ran(timings.pass(name).map_or(0.0, |t| t.median_ms))
            } else if report.reused.contains(&name) {
                PassStatus::Cached
            } else {
                return None;
            };
            Some((name, status))
        })
        .collect()
}

/// Sum of the passes' GPU times in the frame.
pub fn gpu_ms(lines: &[(&'static str, PassStatus)]) -> f64 {
    lines
        .iter()
        .map(|(_, s)| match s {
            PassStatus::Ran(ms) => *ms,
            _ => 0.0,
        })
        .sum()
}

/// Frames per second over the last second of presented frames.
#[derive(Clone, Debug, Default)]
pub struct FpsCounter {
    frames: VecDeque<Instant>,
}

impl FpsCounter {
    /// Records a presented frame.
    pub fn frame(&mut self, now: Instant) {
        self.frames.push_back(now);
        while self.frames.len() > 2 && now.duration_since(self.frames[0]) > Duration::from_secs(1) {
            self.frames.pop_front();
        }
    }

    /// Frames per second (0 before two frames).
    pub fn fps(&self) -> f64 {
        match (self.frames.front(), self.frames.back()) {
            (Some(a), Some(b)) if self.frames.len() >= 2 && b > a => {
                (self.frames.len() - 1) as f64 / b.duration_since(*a).as_secs_f64()
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use inkwash_gpu::PassTiming;

    #[test]
    fn lines_show_times_skips_and_reuse() {
        let report = FrameReport {
            ran: vec!["paper", "output"],
            skipped: vec!["wobble"],
            reused: vec!["geometry", "edge", "pigment"],
            region: None,
            tiles: 0,
            shaded: 0,
        };
        let t = |name: &str, ms| PassTiming {
            name: name.into(),
            median_ms: ms,
            min_ms: ms,
            max_ms: ms,
            runs: 1,
            skipped: false,
            reused: 0,
        };
        let timings = Timings {
            adapter: inkwash_gpu::timing::TimingAdapter {
                name: "x".into(),
                backend: "vulkan".into(),
                device_type: "Cpu".into(),
            },
            width: 1,
            height: 1,
            frames: 1,
            variant: "multipass".into(),
            passes: vec![t("paper", 1.5), t("output", 0.25)],
            frame_median_ms: 2.0,
            post_median_ms: 1.75,
            copy_floor_median_ms: None,
            copy_floor_format_median_ms: None,
            intermediate_format: "rgba16float".into(),
            accuracy: String::new(),
            timer: "gpu-timestamp".into(),
            painted_region: None,
            phases: None,
        };
        let lines = pass_lines(&timings, &report);
        assert_eq!(
            lines,
            vec![
                ("geometry", PassStatus::Cached),
                ("wobble", PassStatus::Skipped),
                ("edge", PassStatus::Cached),
                ("pigment", PassStatus::Cached),
                ("paper", PassStatus::Ran(1.5)),
                ("output", PassStatus::Ran(0.25)),
            ]
        );
        assert_eq!(gpu_ms(&lines), 1.75);
        assert_eq!(PassStatus::Skipped.to_string().trim(), "skipped");
        assert_eq!(PassStatus::Ran(1.5).to_string().trim(), "1.50 ms");
    }

    #[test]
    fn fps_counts_the_last_second() {
        let mut c = FpsCounter::default();
        assert_eq!(c.fps(), 0.0);
        let t0 = Instant::now();
        for i in 0..=30 {
            c.frame(t0 + Duration::from_millis(i * 20));
        }
        assert!((c.fps() - 50.0).abs() < 0.5, "{}", c.fps());
    }
}
