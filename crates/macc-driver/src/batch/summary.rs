//! The batch summary: counts by status and failing stage, and the paper's Table 1 (min, median,
//! mean and max of each stage's time and of the plans' figures) over the solved structures.

use crate::report::{SolveReport, Stage, Status};
use std::collections::BTreeMap;
use std::fmt;

/// min / median / mean / max of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The sample size.
    pub count: usize,
    /// The smallest value.
    pub min: f64,
    /// The median (the mean of the middle two for an even count).
    pub median: f64,
    /// The arithmetic mean.
    pub mean: f64,
    /// The largest value.
    pub max: f64,
}

impl Spread {
    /// `None` for an empty sample. The median of an even count is the mean of the middle two.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let mut v: Vec<f64> = values.into_iter().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            count: n,
            min: v[0],
            median,
            mean: v.iter().sum::<f64>() / n as f64,
            max: v[n - 1],
        })
    }
}

/// The batch summary: counts by status and by failing stage, and Table 1 over the solved.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// How many structures the batch reports.
    pub structures: usize,
    /// How many reports carry each status.
    pub by_status: BTreeMap<Status, usize>,
    /// (stage, status) of the structures that were not solved.
    pub failures: BTreeMap<(Stage, Status), usize>,
    /// Rows of Table 1 over the solved structures: (label, spread).
    pub rows: Vec<(&'static str, Option<Spread>)>,
    /// With more than one heuristic (`--also-heuristic`): how many solved structures report each
    /// heuristic's plan.
    pub reported_heuristics: BTreeMap<String, usize>,
    /// With `--refine N`, over the solved structures: how many were refined, on how many a move
    /// was kept, and the sums of (makespan, sum of costs) before and after.
    pub refinement: Option<RefinementSummary>,
    /// With a fleet and the interface's climb on, over the solved structures: how many were
    /// climbed, on how many a move was kept, and the candidate graphs built in all.
    pub climb: Option<ClimbSummary>,
}

/// The interface's climb over a batch's solved structures (see [`Summary::climb`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClimbSummary {
    /// Structures whose interface climbed (built candidate graphs).
    pub climbed: usize,
    /// Structures on which the climb kept a move.
    pub improved: usize,
    /// Candidate graphs built over all structures.
    pub builds: usize,
}

/// The refinement over a batch's solved structures (see [`Summary::refinement`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RefinementSummary {
    /// Structures the refinement ran on.
    pub refined: usize,
    /// Structures on which it kept a move.
    pub improved: usize,
    /// Sum of the makespans before refinement.
    pub makespan_before: u64,
    /// Sum of the makespans after refinement.
    pub makespan_after: u64,
    /// Sum of the sums of costs before refinement.
    pub sum_of_costs_before: u64,
    /// Sum of the sums of costs after refinement.
    pub sum_of_costs_after: u64,
}

impl Summary {
    /// The summary of a batch's reports.
    pub fn of(reports: &[SolveReport]) -> Summary {
        let mut by_status = BTreeMap::new();
        let mut failures = BTreeMap::new();
        for r in reports {
            *by_status.entry(r.status).or_insert(0) += 1;
            if let (Some(stage), false) = (r.stage, r.is_solved()) {
                *failures.entry((stage, r.status)).or_insert(0) += 1;
            }
        }
        let solved: Vec<&SolveReport> = reports.iter().filter(|r| r.is_solved()).collect();
        let spread = |f: &dyn Fn(&SolveReport) -> Option<f64>| {
            Spread::of(solved.iter().filter_map(|r| f(r)))
        };
        let rows = vec![
            ("high level (s)", spread(&|r| r.time_s.high_level)),
            ("interface (s)", spread(&|r| r.time_s.interface)),
            ("low level (s)", spread(&|r| r.time_s.low_level)),
            ("validation (s)", spread(&|r| r.time_s.validation)),
            ("total (s)", spread(&|r| Some(r.time_s.total))),
            (
                "abstract actions",
                spread(&|r| r.abstract_actions.map(|v| v as f64)),
            ),
            (
                "scaffold blocks",
                spread(&|r| r.scaffold_blocks.map(|v| v as f64)),
            ),
            ("makespan", spread(&|r| r.makespan.map(|v| v as f64))),
            (
                "sum of costs",
                spread(&|r| r.sum_of_costs.map(|v| v as f64)),
            ),
            (
                "SoC lower bound",
                spread(&|r| r.soc_lower_bound.map(|v| v as f64)),
            ),
            ("robots used", spread(&|r| r.robots_used.map(|v| v as f64))),
        ];
        let mut reported_heuristics = BTreeMap::new();
        for h in solved.iter().filter_map(|r| r.heuristic.as_ref()) {
            *reported_heuristics.entry(h.clone()).or_insert(0) += 1;
        }
        let mut refinement: Option<RefinementSummary> = None;
        for r in &solved {
            let (Some(f), Some(makespan), Some(soc)) = (&r.refinement, r.makespan, r.sum_of_costs)
            else {
                continue;
            };
            let sum = refinement.get_or_insert_with(RefinementSummary::default);
            sum.refined += 1;
            sum.improved += usize::from(!f.kept.is_empty());
            sum.makespan_before += f.makespan_before as u64;
            sum.makespan_after += makespan as u64;
            sum.sum_of_costs_before += f.sum_of_costs_before;
            sum.sum_of_costs_after += soc;
        }
        let mut climb: Option<ClimbSummary> = None;
        for c in solved.iter().filter_map(|r| r.climb) {
            let sum = climb.get_or_insert_with(ClimbSummary::default);
            sum.climbed += 1;
            sum.improved += usize::from(c.kept > 0);
            sum.builds += c.builds;
        }
        Summary {
            structures: reports.len(),
            by_status,
            failures,
            rows,
            reported_heuristics,
            refinement,
            climb,
        }
    }

    /// How many structures were solved.
    pub fn solved(&self) -> usize {
        self.by_status.get(&Status::Solved).copied().unwrap_or(0)
    }
}

fn number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

impl fmt::Display for Summary {
    /// A markdown table in the form of the paper's Table 1, after the counts.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let counts: Vec<String> = Status::ALL
            .iter()
            .map(|s| {
                format!(
                    "{} {}",
                    s.name(),
                    self.by_status.get(s).copied().unwrap_or(0)
                )
            })
            .collect();
        writeln!(f, "structures: {} ({})", self.structures, counts.join(", "))?;
        if !self.failures.is_empty() {
            let fails: Vec<String> = self
                .failures
                .iter()
                .map(|((stage, status), n)| format!("{} {}: {n}", stage.name(), status.name()))
                .collect();
            writeln!(f, "not solved, by stage: {}", fails.join(", "))?;
        }
        if !self.reported_heuristics.is_empty() {
            let each: Vec<String> = self
                .reported_heuristics
                .iter()
                .map(|(h, n)| format!("{h} {n}"))
                .collect();
            writeln!(f, "plans reported, by heuristic: {}", each.join(", "))?;
        }
        if let Some(r) = &self.refinement {
            writeln!(
                f,
                "refinement: a move kept on {} of {} refined; sum of makespans {} -> {}, of sums of costs {} -> {}",
                r.improved,
                r.refined,
                r.makespan_before,
                r.makespan_after,
                r.sum_of_costs_before,
                r.sum_of_costs_after
            )?;
        }
        if let Some(c) = &self.climb {
            writeln!(
                f,
                "interface climb: a move kept on {} of {} climbed ({} candidate graphs)",
                c.improved, c.climbed, c.builds
            )?;
        }
        writeln!(f, "over the {} solved:", self.solved())?;
        writeln!(f, "| | min | median | mean | max |")?;
        writeln!(f, "|---|---|---|---|---|")?;
        for (label, spread) in &self.rows {
            match spread {
                Some(s) => writeln!(
                    f,
                    "| {label} | {} | {} | {} | {} |",
                    number(s.min),
                    number(s.median),
                    number(s.mean),
                    number(s.max)
                )?,
                None => writeln!(f, "| {label} | – | – | – | – |")?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_counts_the_reported_heuristics() {
        let report = |status: Status, heuristic: Option<&str>| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.valid = Some(status == Status::Solved);
            r.heuristic = heuristic.map(str::to_string);
            r
        };
        let plain = Summary::of(&[report(Status::Solved, None)]);
        assert!(plain.reported_heuristics.is_empty());
        assert!(!plain.to_string().contains("by heuristic"));
        let both = Summary::of(&[
            report(Status::Solved, Some("paper")),
            report(Status::Solved, Some("staircase")),
            report(Status::Solved, Some("paper")),
            // Not solved: its candidate is not counted.
            report(Status::Timeout, Some("staircase")),
        ]);
        assert!(
            both.to_string()
                .contains("plans reported, by heuristic: paper 2, staircase 1\n"),
            "{both}"
        );
    }

    #[test]
    fn summary_sums_the_refinement() {
        let report = |status: Status, before: (usize, u64), after: (usize, u64), kept: usize| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.valid = Some(status == Status::Solved);
            r.makespan = Some(after.0);
            r.sum_of_costs = Some(after.1);
            r.refinement = Some(crate::Refinement {
                evaluated: 10,
                screened_out: 20,
                not_executable: 3,
                same_order: 2,
                makespan_before: before.0,
                sum_of_costs_before: before.1,
                kept: vec![macc_highlevel::MoveKind::Shift; kept],
                climbs: 2,
                stopped: crate::RefinementStop::Budget,
                seconds: 0.1,
            });
            r
        };
        let plain = Summary::of(&[SolveReport::new("s", "auto".into(), "astar".into())]);
        assert_eq!(plain.refinement, None);
        assert!(!plain.to_string().contains("refinement"));
        let summary = Summary::of(&[
            report(Status::Solved, (40, 200), (38, 202), 2),
            report(Status::Solved, (20, 90), (20, 90), 0),
            // Not solved: not counted.
            report(Status::Timeout, (10, 10), (9, 9), 1),
        ]);
        assert!(
            summary.to_string().contains(
                "refinement: a move kept on 1 of 2 refined; sum of makespans 60 -> 58, of sums of costs 290 -> 292\n"
            ),
            "{summary}"
        );
    }

    #[test]
    fn summary_counts_the_interface_climb() {
        let report = |status: Status, kept: usize| {
            let mut r = SolveReport::new("s", "auto".to_string(), "astar".to_string());
            r.status = status;
            r.climb = Some(macc_adg::ClimbStats { builds: 50, kept });
            r
        };
        let plain = Summary::of(&[SolveReport::new("s", "auto".into(), "astar".into())]);
        assert_eq!(plain.climb, None);
        assert!(!plain.to_string().contains("climb"));
        let summary = Summary::of(&[
            report(Status::Solved, 2),
            report(Status::Solved, 0),
            // Not solved: not counted.
            report(Status::Timeout, 1),
        ]);
        assert_eq!(
            summary.climb,
            Some(ClimbSummary {
                climbed: 2,
                improved: 1,
                builds: 100
            })
        );
        assert!(
            summary.to_string().contains(
                "interface climb: a move kept on 1 of 2 climbed (100 candidate graphs)\n"
            ),
            "{summary}"
        );
    }

    #[test]
    fn spread_statistics() {
        let s = Spread::of([4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.min, s.median, s.mean, s.max), (1.0, 2.5, 2.5, 4.0));
        assert_eq!(Spread::of([7.0]).unwrap().median, 7.0);
        assert!(Spread::of([]).is_none());
    }
}
