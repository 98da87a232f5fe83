//! The journal of a run (`cargo xtask mutate --journal FILE`): one JSON line per judged
//! mutant, appended as soon as it is judged, so that a run of every mutant (hours on
//! lavapipe) survives an interruption and resumes where it stopped.
//!
//! A line is reused only when its `fingerprint` matches the run's ([`fingerprint`]): the same
//! shaders, byte for byte (so the same mutants), the same prop cases and seed, and the goldens
//! on or off alike. Each line also records the `suite` that judged it (a hash of the xtask
//! executable, so of the prop and golden code) and the git commit; the summary says how many
//! verdicts were reused and from how many suites, so a resumed run cannot pass for one it is
//! not.
//!
//! Why a survivor survived is not stored: it is looked up again in [`super::EQUIVALENT`]
//! when the line is read, so a reason added later applies to old lines too.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{bail, Context, Result};
use serde_json::{json, Value};

use super::equivalents::{known_survivor, Kind};
use super::report::{Judged, Verdict};
use super::Mutant;

/// What makes two runs' verdicts interchangeable: the shaders (every `.wgsl` file's name and
/// bytes), the prop cases per pass, the seed and whether the goldens judge. FNV-1a 64, hex.
pub fn fingerprint(shaders: &Path, cases: u32, seed: u64, goldens: bool) -> Result<String> {
    let mut bytes = Vec::new();
    for f in crate::validate::wgsl_files(shaders) {
        let b = std::fs::read(shaders.join(&f)).with_context(|| format!("reading {f}"))?;
        bytes.extend_from_slice(f.as_bytes());
        bytes.push(0);
        bytes.extend_from_slice(&(b.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&b);
    }
    bytes.extend_from_slice(format!("cases={cases} seed={seed} goldens={goldens}").as_bytes());
    Ok(format!("{:016x}", inkwash_math::texture::fnv1a64(&bytes)))
}

/// The suite that judges: a hash of the running xtask executable (`unknown` if it cannot be
/// read), and the git commit of the tree (`-dirty` when it has changes; `none` without git).
pub fn suite() -> (String, String) {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|p| std::fs::read(p).ok())
        .map(|b| format!("{:016x}", inkwash_math::texture::fnv1a64(&b)))
        .unwrap_or_else(|| "unknown".to_string());
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(crate::paths::root())
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(c) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c}-dirty")
            } else {
                c
            }
        }
        None => "none".to_string(),
    };
    (exe, commit)
}

/// A verdict read back: the verdict, the golden case that kills alone, the time it took and
/// the suite that judged it.
pub struct Entry {
    /// The verdict, with a survivor's reason looked up again.
    pub verdict: Verdict,
    /// [`Judged::golden`].
    pub golden: Option<String>,
    /// [`Judged::time`].
    pub time: Duration,
    /// The suite (executable hash) that judged it.
    pub suite: String,
}

/// An open journal: the verdicts already in it for this fingerprint, and the file to append to.
pub struct Journal {
    path: PathBuf,
    fingerprint: String,
    suite: (String, String),
    entries: HashMap<String, Entry>,
    /// Lines of the file with another fingerprint (ignored).
    pub stale: usize,
}

fn verdict_fields(v: &Verdict) -> (&'static str, String) {
    match v {
        Verdict::KilledByValidate(w) => ("validate", w.clone()),
        Verdict::KilledByProp(w) => ("prop", w.clone()),
        Verdict::KilledByGolden(w) => ("golden", w.clone()),
        Verdict::Survived(_) | Verdict::SurvivedKnown(_) => ("survived", String::new()),
        Verdict::Error(e) => ("error", e.clone()),
    }
}

/// The survivor verdict of `m`, its reason looked up in the table.
pub fn survivor(m: &Mutant) -> Verdict {
    match known_survivor(m) {
        Some(e) if e.kind == Kind::Equivalent => Verdict::Survived(Some(e.why)),
        Some(e) => Verdict::SurvivedKnown(e.why),
        None => Verdict::Survived(None),
    }
}

impl Journal {
    /// Opens (or creates) the journal at `path` for runs with this `fingerprint`.
    ///
    /// Errors: the file cannot be read, or a line is not a journal entry (named by its number).
    pub fn open(path: &Path, fingerprint: String) -> Result<Journal> {
        let mut j = Journal {
            path: path.to_path_buf(),
            fingerprint,
            suite: suite(),
            entries: HashMap::new(),
            stale: 0,
        };
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
        };
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let bad = || format!("{}:{}: not a mutate journal line", path.display(), i + 1);
            let v: Value = serde_json::from_str(line).with_context(bad)?;
            let s = |k: &str| v.get(k).and_then(Value::as_str).map(str::to_string);
            let (Some(fp), Some(mutant), Some(kind)) = (s("fingerprint"), s("mutant"), s("verdict")) else {
                bail!("{}", bad());
            };
            if fp != j.fingerprint {
                j.stale += 1;
                continue;
            }
            let detail = s("detail").unwrap_or_default();
            let verdict = match kind.as_str() {
                "validate" => Verdict::KilledByValidate(detail),
                "prop" => Verdict::KilledByProp(detail),
                "golden" => Verdict::KilledByGolden(detail),
                // The reason is filled in by `get`, which has the mutant.
                "survived" => Verdict::Survived(None),
                "error" => Verdict::Error(detail),
                other => bail!("{}: unknown verdict {other:?}", bad()),
            };
            j.entries.insert(
                mutant,
                Entry {
                    verdict,
                    golden: s("golden"),
                    time: Duration::from_secs_f64(v.get("time_s").and_then(Value::as_f64).unwrap_or(0.0)),
                    suite: s("suite").unwrap_or_else(|| "unknown".to_string()),
                },
            );
        }
        Ok(j)
    }

    /// The verdict already recorded for `m`, if any (a run error is never reused: it is
    /// judged again).
    pub fn get(&self, m: &Mutant) -> Option<Entry> {
        let e = self.entries.get(&m.describe())?;
        let verdict = match &e.verdict {
            Verdict::Error(_) => return None,
            Verdict::Survived(_) => survivor(m),
            v => v.clone(),
        };
        Some(Entry {
            verdict,
            golden: e.golden.clone(),
            time: e.time,
            suite: e.suite.clone(),
        })
    }

    /// The suite this process judges with (its executable hash).
    pub fn this_suite(&self) -> &str {
        &self.suite.0
    }

    /// Appends one judged mutant (and flushes it to disk).
    pub fn append(&mut self, j: &Judged) -> Result<()> {
        let (kind, detail) = verdict_fields(&j.verdict);
        let line = json!({
            "fingerprint": self.fingerprint,
            "mutant": j.mutant.describe(),
            "verdict": kind,
            "detail": detail,
            "golden": j.golden,
            "time_s": j.time.as_secs_f64(),
            "suite": self.suite.0,
            "commit": self.suite.1,
        });
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("opening {}", self.path.display()))?;
        writeln!(f, "{line}").with_context(|| format!("writing {}", self.path.display()))?;
        f.sync_data().ok();
        Ok(())
    }
}
