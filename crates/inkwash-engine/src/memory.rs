//! Memory preflight: a frame whose buffers cannot fit in memory is refused with one error line
//! before anything big is allocated. Without it, the first allocation that fails aborts the
//! process (Rust's allocation-failure handler), with no `error:` line and no clean exit code.

use anyhow::{bail, Result};

/// Peak bytes per output pixel of one frame, all buffers together, rounded up from what was
/// measured (peak resident set, slope between 512² and 2048² sphere renders): CPU reference
/// about 116 B/px (f32 G-buffer, four post images, textures), GPU on lavapipe about 107 B/px
/// (lavapipe's "device" memory is host memory; a discrete GPU needs less host memory, but
/// the readback and the textures still live here).
pub const BYTES_PER_PIXEL: u64 = 128;

/// Fixed overhead of the process besides the per-pixel buffers (code, a GPU instance, a
/// mesh), a round figure above the ~140 MiB of a small GPU render.
pub const BASE_BYTES: u64 = 256 << 20;

/// The memory a `width × height` frame needs, by [`BYTES_PER_PIXEL`] and [`BASE_BYTES`]
/// (saturating: never overflows).
pub fn frame_bytes(width: u32, height: u32) -> u64 {
    (u64::from(width) * u64::from(height))
        .saturating_mul(BYTES_PER_PIXEL)
        .saturating_add(BASE_BYTES)
}

/// The memory this process can still get, in bytes: the smaller of the system's available
/// memory (`MemAvailable + SwapFree` in `/proc/meminfo`) and the address-space limit
/// (`RLIMIT_AS`, `ulimit -v`, in `/proc/self/limits`) less what is mapped already (`VmSize`).
/// `None` where neither is known (not Linux): then nothing is checked.
pub fn available_bytes() -> Option<u64> {
    let kib_field = |text: &str, key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|k| k * 1024)
    };
    let system = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| Some(kib_field(&m, "MemAvailable:")? + kib_field(&m, "SwapFree:").unwrap_or(0)));
    let limit = std::fs::read_to_string("/proc/self/limits").ok().and_then(|l| {
        let line = l.lines().find(|l| l.starts_with("Max address space"))?;
        let soft: u64 = line["Max address space".len()..]
            .split_whitespace()
            .next()?
            .parse()
            .ok()?;
        let mapped = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| kib_field(&s, "VmSize:"))
            .unwrap_or(0);
        Some(soft.saturating_sub(mapped))
    });
    match (system, limit) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// An error unless a `width × height` frame ([`frame_bytes`]) fits in [`available_bytes`].
///
/// # Errors
/// One line naming the size, the estimate and what is available.
pub fn check_frame_fits(width: u32, height: u32) -> Result<()> {
    let need = frame_bytes(width, height);
    match available_bytes() {
        Some(have) if need > have => bail!(
            "a {width}×{height} frame needs about {} of memory, but only {} is available; \
             render a smaller size",
            gib(need),
            gib(have)
        ),
        _ => Ok(()),
    }
}

fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / f64::from(1u32 << 30))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimates_and_availability() {
        assert_eq!(frame_bytes(0, 0), BASE_BYTES);
        assert_eq!(frame_bytes(16384, 16384), BASE_BYTES + (1u64 << 28) * BYTES_PER_PIXEL);
        assert_eq!(frame_bytes(u32::MAX, u32::MAX), u64::MAX);
        if cfg!(target_os = "linux") {
            let have = available_bytes().expect("/proc is readable");
            assert!(have > 0);
            check_frame_fits(64, 48).unwrap();
            let e = check_frame_fits(u32::MAX, u32::MAX).unwrap_err().to_string();
            assert!(e.contains("frame needs about") && e.contains("is available"), "{e}");
        }
    }
}
