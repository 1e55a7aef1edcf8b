//! The directions of the effects the paper states in its §IV-A discussion (which scenario has
//! the higher or lower value of which metric, or no change), checked on the paper's own numbers
//! and on ours.
//!
//! Each claim compares a scenario with a baseline by the relative difference of their means,
//! `(scenario − baseline) / baseline`. A directional claim is reproduced when that difference has
//! the stated sign (strictly: 0 is not reproduced). A "no change" claim is reproduced when
//! |difference| ≤ its tolerance, fixed per metric so that the paper's own A vs A_NC pairs pass with
//! margin (the paper's |differences| in Tables II, III are in brackets):
//! BAC 2 % (0.4 %, 1.0 %), wheel rotation per metre 5 % (1.0 %, 2.3 %), loops per metre 5 %
//! (2.0 %, 1.2 %), ATE RMSE 20 % (15 %, 10 %; its trial-to-trial std is 40–70 % of its mean).
//!
//! "Y0 has the lowest BAC" compares Y0 (and, as a second claim, Y0_NC) with the lowest BAC among
//! the other scenarios present in our sweep; the paper's side takes its own lowest among the same
//! scenarios. Claims on the normalised entropy come from the paper's text and figures only, so
//! they have no paper number. A claim is listed for a world only when both of its scenarios (for
//! the lowest-of claims: the scenario and at least one other) have complete trials.

use super::csv;
use super::metric::Metric;
use super::paper::{PaperRow, paper_row};
use super::stats::{Stat, relative_difference};
use super::tables::WorldTable;

/// What a claim says about `(scenario − baseline) / baseline`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Expect {
    /// The scenario's mean is higher: difference > 0.
    Higher,
    /// The scenario's mean is lower: difference < 0.
    Lower,
    /// No change: |difference| ≤ `tolerance` (a fraction, 0.05 = 5 %).
    NoChange { tolerance: f64 },
}

impl Expect {
    /// Short text for the tables: `higher`, `lower`, `no change (±5 %)`.
    pub fn describe(self) -> String {
        match self {
            Expect::Higher => "higher".to_owned(),
            Expect::Lower => "lower".to_owned(),
            Expect::NoChange { tolerance } => format!("no change (±{:.0} %)", tolerance * 100.0),
        }
    }
}

/// What a claim's scenario is compared with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Baseline {
    Scenario(&'static str),
    /// The one of these scenarios with the lowest mean (of those present).
    LowestOf(&'static [&'static str]),
}

/// One statement of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Claim {
    pub scenario: &'static str,
    pub baseline: Baseline,
    pub metric: Metric,
    pub expect: Expect,
    /// What the paper says, in short.
    pub stated: &'static str,
}

impl Claim {
    /// A stable identifier: `hh_vs_a_wheel_rot_per_m`, `y0_vs_lowest_other_bac`.
    pub fn id(&self) -> String {
        let base = match self.baseline {
            Baseline::Scenario(s) => s,
            Baseline::LowestOf(_) => "lowest_other",
        };
        format!("{}_vs_{}_{}", self.scenario, base, self.metric.key())
    }
}

/// Whether a claim holds on one set of numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    /// No number to decide on (a mean missing, or a baseline of 0).
    Undetermined,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "yes",
            Verdict::NotReproduced => "no",
            Verdict::Undetermined => "n/a",
        }
    }
}

const NON_Y0: &[&str] = &["a", "a_nc", "hh", "hh_nc", "oc", "oc_nc"];
const BAC_MERGED: &str = "BAC ≈1.5–5 % higher with the merged estimate";
const ATE_MERGED: &str = "ATE ≈10–40 % lower with the merged estimate";
const LOOPS_MERGED: &str = "loop closures ≈10–30 % more frequent with the merged estimate";
const ENTROPY_MERGED: &str = "entropy diverges after ≈20 m, the merged estimate lower (figures)";
const A_SAME: &str = "merging does not alter the baseline's results";

const fn claim(
    scenario: &'static str,
    baseline: &'static str,
    metric: Metric,
    expect: Expect,
    stated: &'static str,
) -> Claim {
    Claim {
        scenario,
        baseline: Baseline::Scenario(baseline),
        metric,
        expect,
        stated,
    }
}

/// The claims checked, in report order.
pub const CLAIMS: &[Claim] = &[
    claim(
        "hh",
        "a",
        Metric::WheelRotationPerMetre,
        Expect::Lower,
        "≈20 % less wheel rotation per metre when camera and base both rotate",
    ),
    claim("hh", "hh_nc", Metric::Bac, Expect::Higher, BAC_MERGED),
    claim("oc", "oc_nc", Metric::Bac, Expect::Higher, BAC_MERGED),
    claim("y0", "y0_nc", Metric::Bac, Expect::Higher, BAC_MERGED),
    claim("hh", "hh_nc", Metric::AteRmse, Expect::Lower, ATE_MERGED),
    claim("oc", "oc_nc", Metric::AteRmse, Expect::Lower, ATE_MERGED),
    claim("y0", "y0_nc", Metric::AteRmse, Expect::Lower, ATE_MERGED),
    claim(
        "hh",
        "hh_nc",
        Metric::LoopsPerMetre,
        Expect::Higher,
        LOOPS_MERGED,
    ),
    claim(
        "oc",
        "oc_nc",
        Metric::LoopsPerMetre,
        Expect::Higher,
        LOOPS_MERGED,
    ),
    claim(
        "y0",
        "y0_nc",
        Metric::LoopsPerMetre,
        Expect::Lower,
        "the exception to more loop closures: Y0_NC has more",
    ),
    claim(
        "hh",
        "hh_nc",
        Metric::NormalizedEntropy,
        Expect::Lower,
        ENTROPY_MERGED,
    ),
    claim(
        "oc",
        "oc_nc",
        Metric::NormalizedEntropy,
        Expect::Lower,
        ENTROPY_MERGED,
    ),
    claim(
        "y0",
        "y0_nc",
        Metric::NormalizedEntropy,
        Expect::Lower,
        ENTROPY_MERGED,
    ),
    claim(
        "a",
        "a_nc",
        Metric::Bac,
        Expect::NoChange { tolerance: 0.02 },
        A_SAME,
    ),
    claim(
        "a",
        "a_nc",
        Metric::WheelRotationPerMetre,
        Expect::NoChange { tolerance: 0.05 },
        A_SAME,
    ),
    claim(
        "a",
        "a_nc",
        Metric::AteRmse,
        Expect::NoChange { tolerance: 0.20 },
        A_SAME,
    ),
    claim(
        "a",
        "a_nc",
        Metric::LoopsPerMetre,
        Expect::NoChange { tolerance: 0.05 },
        A_SAME,
    ),
    claim(
        "oc",
        "hh",
        Metric::LoopsPerMetre,
        Expect::Higher,
        "not rotating the base brings more loop closures",
    ),
    claim(
        "oc",
        "hh",
        Metric::WheelRotationPerMetre,
        Expect::Lower,
        "the semi-holonomic robot keeps a low wheel rotation",
    ),
    claim(
        "oc",
        "hh",
        Metric::NormalizedEntropy,
        Expect::Lower,
        "the semi-holonomic robot reaches a lower normalised entropy (figures)",
    ),
    Claim {
        scenario: "y0",
        baseline: Baseline::LowestOf(NON_Y0),
        metric: Metric::Bac,
        expect: Expect::Lower,
        stated: "the non-holonomic robot (Y0, Y0_NC) is the worst in BAC",
    },
    Claim {
        scenario: "y0_nc",
        baseline: Baseline::LowestOf(NON_Y0),
        metric: Metric::Bac,
        expect: Expect::Lower,
        stated: "the non-holonomic robot (Y0, Y0_NC) is the worst in BAC",
    },
];

/// Whether `difference` (a relative difference) is what `expect` says.
pub fn verdict(difference: Option<f64>, expect: Expect) -> Verdict {
    let Some(d) = difference.filter(|d| d.is_finite()) else {
        return Verdict::Undetermined;
    };
    let holds = match expect {
        Expect::Higher => d > 0.0,
        Expect::Lower => d < 0.0,
        Expect::NoChange { tolerance } => d.abs() <= tolerance,
    };
    if holds {
        Verdict::Reproduced
    } else {
        Verdict::NotReproduced
    }
}

/// A claim checked on one world.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectionRow {
    pub world: String,
    pub claim: Claim,
    /// The baseline scenario our difference is against (resolved for [`Baseline::LowestOf`]).
    pub baseline: String,
    /// The paper's baseline scenario: `None` when the paper has no number for the claim.
    pub paper_baseline: Option<String>,
    /// `(ours(scenario) − ours(baseline)) / ours(baseline)`.
    pub ours: Option<f64>,
    pub ours_verdict: Verdict,
    /// The same on the paper's means of this world.
    pub paper: Option<f64>,
    pub paper_verdict: Verdict,
}

/// The means a claim compares, from one source: `mean(scenario)` and the resolved baseline.
fn resolve<'s>(
    claim: &Claim,
    present: &[&'s str],
    mean: impl Fn(&str) -> Option<f64>,
) -> Option<(f64, &'s str, f64)> {
    let value = mean(claim.scenario)?;
    let (name, base) = match claim.baseline {
        Baseline::Scenario(b) => {
            let name = present.iter().find(|p| **p == b)?;
            (*name, mean(b)?)
        }
        Baseline::LowestOf(set) => present
            .iter()
            .filter(|p| set.contains(*p))
            .filter_map(|p| mean(p).map(|m| (*p, m)))
            // The first of equal lows, in `present` (table) order.
            .fold(None, |best: Option<(&str, f64)>, (p, m)| match best {
                Some((_, b)) if b <= m => best,
                _ => Some((p, m)),
            })?,
    };
    Some((value, name, base))
}

/// The claims whose scenarios `table` has, checked on it and on the paper's numbers.
pub fn world_directions(table: &WorldTable, paper: &[PaperRow]) -> Vec<DirectionRow> {
    let present: Vec<&str> = table.rows.iter().map(|r| r.scenario.as_str()).collect();
    let mut out = Vec::new();
    for claim in CLAIMS {
        if !present.contains(&claim.scenario) {
            continue;
        }
        let baseline_present: Vec<&str> = match claim.baseline {
            Baseline::Scenario(b) => present.iter().copied().filter(|p| *p == b).collect(),
            Baseline::LowestOf(set) => present
                .iter()
                .copied()
                .filter(|p| set.contains(p))
                .collect(),
        };
        if baseline_present.is_empty() {
            continue;
        }
        let ours_mean = |s: &str| {
            table
                .row(s)
                .and_then(|r| r.stat(claim.metric))
                .map(|st: Stat| st.mean)
        };
        let paper_mean = |s: &str| {
            paper_row(paper, &table.world, s)
                .and_then(|r| r.stat(claim.metric))
                .map(|st| st.mean)
        };
        let ours = resolve(claim, &baseline_present, ours_mean);
        let theirs = resolve(claim, &baseline_present, paper_mean);
        let ours_diff = ours.and_then(|(v, _, b)| relative_difference(v, b));
        let paper_diff = theirs.and_then(|(v, _, b)| relative_difference(v, b));
        let baseline = match (ours, claim.baseline) {
            (Some((_, name, _)), _) => name.to_owned(),
            (None, Baseline::Scenario(b)) => b.to_owned(),
            (None, Baseline::LowestOf(_)) => "lowest other".to_owned(),
        };
        out.push(DirectionRow {
            world: table.world.clone(),
            claim: *claim,
            baseline,
            paper_baseline: theirs.map(|(_, name, _)| name.to_owned()),
            ours: ours_diff,
            ours_verdict: verdict(ours_diff, claim.expect),
            paper: paper_diff,
            paper_verdict: verdict(paper_diff, claim.expect),
        });
    }
    out
}

/// [`world_directions`] of every table, in table order.
pub fn directions(tables: &[WorldTable], paper: &[PaperRow]) -> Vec<DirectionRow> {
    tables
        .iter()
        .flat_map(|t| world_directions(t, paper))
        .collect()
}

/// The header of `directions.csv`.
pub const DIRECTIONS_HEADER: &str = "world,claim,scenario,baseline,metric,expect,ours,\
ours_reproduced,paper_baseline,paper,paper_reproduced,stated";

/// `directions.csv`: one line per [`DirectionRow`]; differences as fractions, verdicts `yes`,
/// `no` or `n/a`.
pub fn directions_csv(rows: &[DirectionRow]) -> String {
    let mut out = csv::Document::new(DIRECTIONS_HEADER.split(','));
    for r in rows {
        out.record([
            r.world.clone(),
            r.claim.id(),
            r.claim.scenario.to_owned(),
            r.baseline.clone(),
            r.claim.metric.key().to_owned(),
            r.claim.expect.describe(),
            csv::number(r.ours),
            r.ours_verdict.as_str().to_owned(),
            r.paper_baseline.clone().unwrap_or_default(),
            csv::number(r.paper),
            r.paper_verdict.as_str().to_owned(),
            r.claim.stated.to_owned(),
        ]);
    }
    out.finish()
}
