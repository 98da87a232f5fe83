//! The outcome of a run: each mutant's [`Verdict`], the counts and the mutation score
//! ([`Report::summary`]).

use std::fmt::Write as _;
use std::time::Duration;

use super::Mutant;

/// How a mutant ended.
#[derive(Clone, Debug)]
pub enum Verdict {
    /// naga rejected it (or wgpu did when compiling the renderer): the first line of the
    /// diagnostic.
    KilledByValidate(String),
    /// A property failed: which.
    KilledByProp(String),
    /// A golden case failed: which.
    KilledByGolden(String),
    /// Nothing noticed; `Some(reason)` if it is a known equivalent mutant.
    Survived(Option<&'static str>),
    /// Nothing noticed, for a known reason that is not equivalence (device-dependent, or
    /// equal only within rounding): a survivor in the score.
    SurvivedKnown(&'static str),
    /// The run itself failed.
    Error(String),
}

/// One mutant as judged.
#[derive(Clone, Debug)]
pub struct Judged {
    /// The mutant.
    pub mutant: Mutant,
    /// Its verdict: validate, then prop, then the goldens, the first that kills it.
    pub verdict: Verdict,
    /// The GPU golden case that kills it on its own, whatever prop said (`None`: the goldens
    /// pass it, were not run, or it does not compile). What the goldens alone catch.
    pub golden: Option<String>,
    /// How long judging it took.
    pub time: Duration,
}

/// The outcome of a run.
pub struct Report {
    /// Each mutant and its verdict.
    pub results: Vec<Judged>,
    /// Mutants generated before the budget.
    pub generated: usize,
    /// Wall time.
    pub elapsed: Duration,
    /// Verdicts read from the journal instead of judged in this run.
    pub reused: usize,
    /// How many suites (xtask executables) judged the verdicts, with a journal (0: none).
    pub suites: usize,
}

impl Report {
    fn count(&self, f: impl Fn(&Verdict) -> bool) -> usize {
        self.results.iter().filter(|j| f(&j.verdict)).count()
    }
    /// Killed by prop, and also by the goldens alone.
    pub fn prop_kills_the_goldens_catch(&self) -> usize {
        self.results
            .iter()
            .filter(|j| matches!(j.verdict, Verdict::KilledByProp(_)) && j.golden.is_some())
            .count()
    }
    /// Killed by a test (prop or golden).
    pub fn killed_by_tests(&self) -> usize {
        self.count(|v| matches!(v, Verdict::KilledByProp(_) | Verdict::KilledByGolden(_)))
    }
    /// Killed because they do not compile.
    pub fn killed_by_validate(&self) -> usize {
        self.count(|v| matches!(v, Verdict::KilledByValidate(_)))
    }
    /// Survivors known to be equivalent.
    pub fn equivalent(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Survived(Some(_))))
    }
    /// Survivors that are missing tests (the known, not equivalent ones too).
    pub fn missing(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Survived(None) | Verdict::SurvivedKnown(_)))
    }
    /// Killed mutants that an [`super::EQUIVALENT`] entry explains as surviving: entries a
    /// test now contradicts.
    pub fn killed_though_listed(&self) -> Vec<&Mutant> {
        self.results
            .iter()
            .filter(|j| {
                matches!(
                    j.verdict,
                    Verdict::KilledByProp(_) | Verdict::KilledByGolden(_) | Verdict::KilledByValidate(_)
                )
            })
            .filter(|j| super::known_survivor(&j.mutant).is_some())
            .map(|j| &j.mutant)
            .collect()
    }
    /// Runs that failed.
    pub fn errors(&self) -> usize {
        self.count(|v| matches!(v, Verdict::Error(_)))
    }
    /// `killed / (mutants − equivalent)` over every mutant run, in percent.
    pub fn score(&self) -> f64 {
        let killed = self.killed_by_tests() + self.killed_by_validate();
        let denom = self.results.len() - self.equivalent() - self.errors();
        if denom == 0 {
            100.0
        } else {
            100.0 * killed as f64 / denom as f64
        }
    }
    /// The same over the mutants that compile (what the tests themselves achieve).
    pub fn test_score(&self) -> f64 {
        let denom = self.results.len() - self.equivalent() - self.errors() - self.killed_by_validate();
        if denom == 0 {
            100.0
        } else {
            100.0 * self.killed_by_tests() as f64 / denom as f64
        }
    }

    /// The summary block `cargo xtask mutate` prints.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let n = self.results.len();
        let _ = writeln!(
            s,
            "mutate: {n} mutants run (of {} generated) in {:.0} s",
            self.generated,
            self.elapsed.as_secs_f64()
        );
        if self.suites > 0 {
            let _ = writeln!(
                s,
                "  from the journal:    {} of them, judged before; {} judged now; by {} suite version{}",
                self.reused,
                n - self.reused,
                self.suites,
                if self.suites == 1 { "" } else { "s" }
            );
        }
        let by = |f: &dyn Fn(&Verdict) -> bool| self.count(f);
        let _ = writeln!(
            s,
            "  killed by prop:      {}",
            by(&|v| matches!(v, Verdict::KilledByProp(_)))
        );
        let _ = writeln!(
            s,
            "  killed by golden:    {}",
            by(&|v| matches!(v, Verdict::KilledByGolden(_)))
        );
        let prop_kills = by(&|v| matches!(v, Verdict::KilledByProp(_)));
        let both = self.prop_kills_the_goldens_catch();
        let _ = writeln!(
            s,
            "  the goldens alone:   {} ({both} of the {prop_kills} prop kills, {:.0}%, and the {} prop missed)",
            both + by(&|v| matches!(v, Verdict::KilledByGolden(_))),
            100.0 * both as f64 / prop_kills.max(1) as f64,
            by(&|v| matches!(v, Verdict::KilledByGolden(_)))
        );
        let _ = writeln!(
            s,
            "  killed by validate:  {} (do not compile)",
            self.killed_by_validate()
        );
        let _ = writeln!(
            s,
            "  survived:            {} ({} equivalent, {} missing a test)",
            self.equivalent() + self.missing(),
            self.equivalent(),
            self.missing()
        );
        if self.errors() > 0 {
            let _ = writeln!(s, "  errors:              {}", self.errors());
        }
        let listed = self.killed_though_listed();
        if !listed.is_empty() {
            let _ = writeln!(
                s,
                "  killed, yet listed as equivalent or known ({}): a test now reaches them (the entry is stale, or the helper is tested beyond its callers)",
                listed.len()
            );
            for m in listed {
                let _ = writeln!(s, "    {}", m.describe());
            }
        }
        let raw = 100.0 * (self.killed_by_tests() + self.killed_by_validate()) as f64 / n.max(1) as f64;
        let _ = writeln!(
            s,
            "mutation score: {:.1}% killed of non-equivalent mutants ({:.1}% of those that compile; raw {:.1}% of all)",
            self.score(),
            self.test_score(),
            raw
        );
        let surv: Vec<&Judged> = self
            .results
            .iter()
            .filter(|j| matches!(j.verdict, Verdict::Survived(_) | Verdict::SurvivedKnown(_)))
            .collect();
        if !surv.is_empty() {
            let _ = writeln!(s, "survivors:");
            for Judged { mutant: m, verdict, .. } in surv {
                let class = match verdict {
                    Verdict::Survived(Some(why)) => format!("equivalent: {why}"),
                    Verdict::SurvivedKnown(why) => format!("MISSING TEST; known, not equivalent: {why}"),
                    _ => "MISSING TEST".to_string(),
                };
                let _ = writeln!(s, "  {}\n      {}\n      [{class}]", m.describe(), m.source_line);
            }
        }
        s
    }
}
