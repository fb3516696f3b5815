//! Verdicts: what a figure's check concludes, and how the checks of a figure combine.

use serde::{Deserialize, Serialize};

/// The outcome of a check, or of a whole figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Verdict {
    /// The measurement supports the thesis's claim beyond its error bar.
    Agrees,
    /// The measurement contradicts the claim beyond its error bar (a reversed trend, a trend
    /// significantly flatter than required, a value outside the band, a plateau that is not
    /// flat within its error).
    Disagrees,
    /// Neither: too few points, failed runs, or error bars too wide to decide.
    Inconclusive,
    /// The figure was not run, for a stated reason (cost, an observable tamis lacks).
    NotAttempted,
}

impl Verdict {
    /// Lower-case word used in reports.
    pub fn word(self) -> &'static str {
        match self {
            Self::Agrees => "agrees",
            Self::Disagrees => "disagrees",
            Self::Inconclusive => "inconclusive",
            Self::NotAttempted => "not attempted",
        }
    }

    /// The verdict of several hard checks: any disagreement wins, then any inconclusive
    /// check; all agreeing is agreement. No check at all is inconclusive.
    pub fn combine(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let mut any = false;
        let mut worst = Verdict::Agrees;
        for v in verdicts {
            any = true;
            worst = match (worst, v) {
                (Verdict::Disagrees, _) | (_, Verdict::Disagrees) => Verdict::Disagrees,
                (Verdict::Inconclusive, _)
                | (_, Verdict::Inconclusive)
                | (_, Verdict::NotAttempted)
                | (Verdict::NotAttempted, _) => Verdict::Inconclusive,
                _ => Verdict::Agrees,
            };
        }
        if any { worst } else { Verdict::Inconclusive }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.word())
    }
}

/// What a criterion measured and concluded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The verdict.
    pub verdict: Verdict,
    /// The measured numbers behind it, with their error bars, in words.
    pub measured: String,
}

impl Outcome {
    /// An outcome.
    pub fn new(verdict: Verdict, measured: impl Into<String>) -> Self {
        Self {
            verdict,
            measured: measured.into(),
        }
    }

    /// An inconclusive outcome, saying why.
    pub fn inconclusive(why: impl Into<String>) -> Self {
        Self::new(Verdict::Inconclusive, why)
    }
}

/// Whether a check decides the figure's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Weight {
    /// Counts in the figure's verdict.
    Hard,
    /// Reported only: it covers one of the thesis's hedges ("semble", "légère", "manque de
    /// données"), so it never decides the figure.
    Soft,
}

/// One sub-claim of a figure, its criterion and what it found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// The sub-claim, e.g. "⟨t⟩ decreases on N_p ∈ [5, 40]".
    pub claim: String,
    /// The criterion, fixed before the runs, e.g. "weighted slope > 2σ, change ≥ 5 %".
    pub criterion: String,
    /// Whether it decides the figure.
    pub weight: Weight,
    /// What it found.
    pub outcome: Outcome,
}

impl Check {
    /// A hard check.
    pub fn hard(claim: impl Into<String>, criterion: impl Into<String>, outcome: Outcome) -> Self {
        Self {
            claim: claim.into(),
            criterion: criterion.into(),
            weight: Weight::Hard,
            outcome,
        }
    }

    /// A soft (reported only) check.
    pub fn soft(claim: impl Into<String>, criterion: impl Into<String>, outcome: Outcome) -> Self {
        Self {
            weight: Weight::Soft,
            ..Self::hard(claim, criterion, outcome)
        }
    }
}

/// The verdict of a figure from its checks (soft checks excluded).
pub fn figure_verdict(checks: &[Check]) -> Verdict {
    Verdict::combine(
        checks
            .iter()
            .filter(|c| c.weight == Weight::Hard)
            .map(|c| c.outcome.verdict),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combination_is_the_worst_hard_verdict() {
        use Verdict::*;
        assert_eq!(Verdict::combine([Agrees, Agrees]), Agrees);
        assert_eq!(Verdict::combine([Agrees, Inconclusive]), Inconclusive);
        assert_eq!(Verdict::combine([Inconclusive, Disagrees]), Disagrees);
        assert_eq!(Verdict::combine([Agrees, NotAttempted]), Inconclusive);
        assert_eq!(Verdict::combine([]), Inconclusive);
        let soft_no = Check::soft("dip", "c", Outcome::new(Disagrees, "m"));
        let hard_yes = Check::hard("falls", "c", Outcome::new(Agrees, "m"));
        assert_eq!(figure_verdict(&[soft_no.clone(), hard_yes]), Agrees);
        assert_eq!(figure_verdict(&[soft_no]), Inconclusive);
    }
}
