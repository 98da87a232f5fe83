//! Golden tolerances per GPU device: `goldens/devices/<device>.toml`.
//!
//! A GPU case's own `[tolerance]` is the bound for a device nobody has measured: the
//! distance of the CPU reference rasteriser's image from the golden, with its derivation in
//! each comment (another rasteriser covers silhouette pixels differently). On a device that
//! has a file here, every GPU case is held to that file's `[tolerance]` instead (on lavapipe,
//! the device CI uses and the goldens were blessed on: exact), or to its `[case."NAME"]`
//! table where that device measurably needs more for one case.
//!
//! ```toml
//! description = "Mesa lavapipe 22.3.6 (llvmpipe, LLVM 15, Vulkan): CI's adapter"
//! adapter = "llvmpipe"          # a substring of the adapter's name (wgpu AdapterInfo::name)
//! driver_info = "Mesa 22.3.6"   # a substring of its driver version (AdapterInfo::driver_info)
//!
//! [tolerance]                   # every GPU case on this device; each line names the device
//! flip_mean = 0.0   # <device>: <why>
//! flip_p99 = 0.0    # …
//! max_abs = 0       # … (8-bit units; required here)
//! mean_abs = 0.0    # …
//!
//! [case."only-edge"]            # optional: one case that needs more, each line commented
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context, Result};
use inkwash_gpu::AdapterReport;
use serde::Deserialize;

use super::case::Tolerance;

/// The folder under `goldens/` that holds one TOML file per device.
pub const DIR: &str = "devices";

/// The TOML form of a device file, as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DeviceFile {
    description: String,
    adapter: String,
    driver_info: String,
    tolerance: Tolerance,
    #[serde(default)]
    case: BTreeMap<String, Tolerance>,
}

/// One measured device: which adapters it is, and the bounds its GPU cases are held to.
#[derive(Clone, Debug)]
pub struct Device {
    /// The file stem: `goldens/devices/<name>.toml`.
    pub name: String,
    /// One line saying what the device is.
    pub description: String,
    /// A substring of the adapter's name.
    pub adapter: String,
    /// A substring of the adapter's driver version.
    pub driver_info: String,
    /// The bound of every GPU case on this device without a table of its own.
    pub tolerance: Tolerance,
    /// The cases that measurably need another bound on this device, by case name.
    pub cases: BTreeMap<String, Tolerance>,
}

impl Device {
    /// True when `adapter` is this device: its name and driver version contain the file's
    /// `adapter` and `driver_info`.
    pub fn matches(&self, adapter: &AdapterReport) -> bool {
        adapter.name.contains(&self.adapter) && adapter.driver_info.contains(&self.driver_info)
    }

    /// The bound of the GPU case `case` on this device.
    pub fn tolerance_for(&self, case: &str) -> Tolerance {
        self.cases.get(case).copied().unwrap_or(self.tolerance)
    }

    /// Where the bound of `case` is written, for reports: `devices/<name>.toml`, with the
    /// case's table when it has one.
    pub fn source_for(&self, case: &str) -> String {
        if self.cases.contains_key(case) {
            format!("{DIR}/{}.toml [case.\"{case}\"]", self.name)
        } else {
            format!("{DIR}/{}.toml", self.name)
        }
    }
}

/// Every device file under `goldens/devices/`, in name order (none when the folder is
/// missing). `cases` are the case names there are: a `[case."NAME"]` table must name one.
///
/// # Errors
///
/// A file that cannot be read or parsed, a bound that is not a finite number ≥ 0, a device
/// `[tolerance]` without `max_abs`, an empty `adapter`, or a case table naming no case.
pub fn load_all(goldens: &Path, cases: &[&str]) -> Result<Vec<Device>> {
    let dir = goldens.join(DIR);
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    super::case::toml_files(&dir)?.iter().map(|p| load(p, cases)).collect()
}

fn load(path: &Path, cases: &[&str]) -> Result<Device> {
    let shown = crate::paths::display(path);
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {shown}"))?;
    let file: DeviceFile = toml::from_str(&text).with_context(|| format!("{shown}: not a device file"))?;
    if file.adapter.is_empty() {
        bail!("{shown}: adapter must name the adapter (a substring of its name)");
    }
    for (table, tol) in std::iter::once(("tolerance".to_string(), &file.tolerance))
        .chain(file.case.iter().map(|(c, t)| (format!("case.\"{c}\""), t)))
    {
        if tol.max_abs.is_none() {
            bail!("{shown}: [{table}] needs max_abs: a measured device bounds every pixel");
        }
        for (metric, bound) in tol.bounds() {
            if !(bound >= 0.0 && bound.is_finite()) {
                bail!("{shown}: [{table}] {metric} = {bound} must be a finite number ≥ 0");
            }
        }
    }
    if let Some(c) = file.case.keys().find(|c| !cases.contains(&c.as_str())) {
        bail!("{shown}: [case.\"{c}\"] names no case (goldens/{c}.toml)");
    }
    let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("").to_string();
    Ok(Device {
        name,
        description: file.description,
        adapter: file.adapter,
        driver_info: file.driver_info,
        tolerance: file.tolerance,
        cases: file.case,
    })
}

/// The first device in `devices` that `adapter` is.
pub fn find<'a>(devices: &'a [Device], adapter: &AdapterReport) -> Option<&'a Device> {
    devices.iter().find(|d| d.matches(adapter))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(name: &str, driver_info: &str) -> AdapterReport {
        AdapterReport {
            name: name.to_string(),
            backend: "vulkan".to_string(),
            device_type: "Cpu".to_string(),
            driver: "llvmpipe".to_string(),
            driver_info: driver_info.to_string(),
        }
    }

    /// The committed device files load, and lavapipe's is exact: every bound 0.
    #[test]
    fn the_committed_devices_load_and_lavapipe_is_exact() {
        let goldens = crate::paths::root().join("goldens");
        let names: Vec<String> = super::super::case::load_all(&goldens)
            .unwrap()
            .into_iter()
            .map(|c| c.name)
            .collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let devices = load_all(&goldens, &names).unwrap();
        let lavapipe = devices
            .iter()
            .find(|d| d.name == "lavapipe")
            .expect("goldens/devices/lavapipe.toml");
        assert!(
            lavapipe.tolerance.bounds().iter().all(|&(_, b)| b == 0.0),
            "{:?}",
            lavapipe.tolerance
        );
        let here = report("llvmpipe (LLVM 15.0.6, 256 bits)", "Mesa 22.3.6 (LLVM 15.0.6)");
        assert_eq!(find(&devices, &here).map(|d| d.name.as_str()), Some("lavapipe"));
        // Another Mesa, or another adapter, is an unknown device: the cases' own bounds.
        assert!(find(&devices, &report("llvmpipe (LLVM 19.1.7, 256 bits)", "Mesa 25.0.7")).is_none());
        assert!(find(&devices, &report("NVIDIA H100", "570.86")).is_none());
    }

    #[test]
    fn a_case_table_must_name_a_case_and_bound_every_pixel() {
        let dir = crate::paths::target_dir().join("golden-devices-selftest");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(DIR)).unwrap();
        let head = "description = \"x\"\nadapter = \"a\"\ndriver_info = \"\"\n[tolerance]\nflip_mean = 0.0\nflip_p99 = 0.0\nmax_abs = 0\nmean_abs = 0.0\n";
        let file = dir.join(DIR).join("d.toml");
        std::fs::write(
            &file,
            format!("{head}[case.\"nope\"]\nflip_mean = 0.0\nflip_p99 = 0.0\nmax_abs = 1\nmean_abs = 0.0\n"),
        )
        .unwrap();
        let e = load_all(&dir, &["yes"]).unwrap_err().to_string();
        assert!(e.contains("names no case"), "{e}");
        std::fs::write(&file, head.replace("max_abs = 0\n", "")).unwrap();
        let e = load_all(&dir, &["yes"]).unwrap_err().to_string();
        assert!(e.contains("needs max_abs"), "{e}");
        std::fs::write(&file, head).unwrap();
        let d = load_all(&dir, &["yes"]).unwrap();
        assert_eq!(d[0].tolerance_for("yes"), d[0].tolerance);
    }
}
