//! The published planner's measured figures (a CSV with columns `structure`, `status`
//! (`SUCCESS` when solved), `abstract_actions`, `makespan`, `sum_of_costs`, `t_high_level_s`,
//! `t_interface_s`, `t_low_level_s`, `t_total_s`, others ignored) and their comparison with
//! merged runs, structure by structure.

use super::RunsError;
use crate::batch::Spread;
use crate::report::SolveReport;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// One structure as the published planner did it.
#[derive(Clone, Debug, PartialEq)]
pub struct Anchor {
    /// The structure's name (the scenario's file stem).
    pub structure: String,
    /// The CSV's status (`SUCCESS`, `HL_TIMEOUT`, …).
    pub status: String,
    /// Its abstract actions.
    pub abstract_actions: Option<usize>,
    /// Its makespan.
    pub makespan: Option<usize>,
    /// Its sum of costs.
    pub sum_of_costs: Option<u64>,
    /// Its high level's seconds.
    pub t_high_level_s: Option<f64>,
    /// Its interface's seconds.
    pub t_interface_s: Option<f64>,
    /// Its low level's seconds.
    pub t_low_level_s: Option<f64>,
    /// Its total seconds.
    pub t_total_s: Option<f64>,
}

impl Anchor {
    /// Whether the published planner solved it.
    pub fn is_solved(&self) -> bool {
        self.status == "SUCCESS"
    }
}

const REQUIRED: [&str; 5] = [
    "structure",
    "status",
    "makespan",
    "sum_of_costs",
    "t_total_s",
];

/// Reads the anchors CSV; a missing column or a cell that is not a number is an error naming
/// the file, the line and the column.
pub fn read_anchors(path: &Path) -> Result<Vec<Anchor>, RunsError> {
    let bad = |reason: String| RunsError::Anchors {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|source| RunsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| bad("empty file".to_string()))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    if let Some(missing) = REQUIRED.iter().find(|c| !columns.contains(c)) {
        return Err(bad(format!("no `{missing}` column in the header")));
    }
    let column = |name: &str| columns.iter().position(|c| *c == name);
    let mut out = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |name: &str| {
            column(name)
                .and_then(|c| cells.get(c).copied())
                .filter(|s| !s.is_empty())
        };
        fn number<T: std::str::FromStr>(
            cell: Option<&str>,
            name: &str,
            line: usize,
        ) -> Result<Option<T>, String> {
            cell.map(|s| {
                s.parse::<T>()
                    .map_err(|_| format!("line {line}: `{s}` in column `{name}` is not a number"))
            })
            .transpose()
        }
        let n = i + 1;
        let structure = cell("structure")
            .ok_or_else(|| bad(format!("line {n}: no structure name")))?
            .to_string();
        out.push(Anchor {
            status: cell("status").unwrap_or("").to_string(),
            abstract_actions: number(cell("abstract_actions"), "abstract_actions", n)
                .map_err(bad)?,
            makespan: number(cell("makespan"), "makespan", n).map_err(bad)?,
            sum_of_costs: number(cell("sum_of_costs"), "sum_of_costs", n).map_err(bad)?,
            t_high_level_s: number(cell("t_high_level_s"), "t_high_level_s", n).map_err(bad)?,
            t_interface_s: number(cell("t_interface_s"), "t_interface_s", n).map_err(bad)?,
            t_low_level_s: number(cell("t_low_level_s"), "t_low_level_s", n).map_err(bad)?,
            t_total_s: number(cell("t_total_s"), "t_total_s", n).map_err(bad)?,
            structure,
        });
    }
    if out.is_empty() {
        return Err(bad("no rows after the header".to_string()));
    }
    Ok(out)
}

/// How often ours is lower, equal, higher than the published planner's figure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Structures where ours is lower.
    pub lower: usize,
    /// Structures where both are equal.
    pub equal: usize,
    /// Structures where ours is higher.
    pub higher: usize,
}

impl Tally {
    fn add<T: Ord>(&mut self, ours: T, theirs: T) {
        match ours.cmp(&theirs) {
            std::cmp::Ordering::Less => self.lower += 1,
            std::cmp::Ordering::Equal => self.equal += 1,
            std::cmp::Ordering::Greater => self.higher += 1,
        }
    }
}

/// Merged runs against the anchors, on the structures both cover.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Structures in both.
    pub covered: usize,
    /// Of the covered, how many ours solved.
    pub ours_solved: usize,
    /// Of the covered, how many the published planner solved.
    pub theirs_solved: usize,
    /// Solved by both: the tallies and spreads below are over these.
    pub both: usize,
    /// Solved by the published planner and not by ours.
    pub only_theirs: Vec<String>,
    /// Abstract actions, ours against theirs.
    pub abstract_actions: Tally,
    /// Makespan, ours against theirs.
    pub makespan: Tally,
    /// Sum of costs, ours against theirs.
    pub sum_of_costs: Tally,
    /// Our total seconds.
    pub total_s_ours: Option<Spread>,
    /// The published planner's total seconds.
    pub total_s_theirs: Option<Spread>,
}

/// Compares reports with anchors, structure by structure.
pub fn compare(reports: &[SolveReport], anchors: &[Anchor]) -> Comparison {
    let ours: BTreeMap<&str, &SolveReport> =
        reports.iter().map(|r| (r.scenario.as_str(), r)).collect();
    let mut c = Comparison {
        covered: 0,
        ours_solved: 0,
        theirs_solved: 0,
        both: 0,
        only_theirs: Vec::new(),
        abstract_actions: Tally::default(),
        makespan: Tally::default(),
        sum_of_costs: Tally::default(),
        total_s_ours: None,
        total_s_theirs: None,
    };
    let (mut t_ours, mut t_theirs) = (Vec::new(), Vec::new());
    for a in anchors {
        let Some(r) = ours.get(a.structure.as_str()) else {
            continue;
        };
        c.covered += 1;
        c.ours_solved += usize::from(r.is_solved());
        c.theirs_solved += usize::from(a.is_solved());
        if a.is_solved() && !r.is_solved() {
            c.only_theirs.push(a.structure.clone());
        }
        if !(a.is_solved() && r.is_solved()) {
            continue;
        }
        c.both += 1;
        if let (Some(x), Some(y)) = (r.abstract_actions, a.abstract_actions) {
            c.abstract_actions.add(x, y);
        }
        if let (Some(x), Some(y)) = (r.makespan, a.makespan) {
            c.makespan.add(x, y);
        }
        if let (Some(x), Some(y)) = (r.sum_of_costs, a.sum_of_costs) {
            c.sum_of_costs.add(x, y);
        }
        if let Some(t) = a.t_total_s {
            t_ours.push(r.time_s.total);
            t_theirs.push(t);
        }
    }
    c.total_s_ours = Spread::of(t_ours);
    c.total_s_theirs = Spread::of(t_theirs);
    c
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "against the published planner: {} structures in both; solved: ours {}, theirs {}, both {}",
            self.covered, self.ours_solved, self.theirs_solved, self.both
        )?;
        if !self.only_theirs.is_empty() {
            writeln!(f, "solved only by theirs: {}", self.only_theirs.join(", "))?;
        }
        for (label, t) in [
            ("abstract actions", self.abstract_actions),
            ("makespan", self.makespan),
            ("sum of costs", self.sum_of_costs),
        ] {
            writeln!(
                f,
                "{label}, ours against theirs on the {} solved by both: lower {}, equal {}, higher {}",
                self.both, t.lower, t.equal, t.higher
            )?;
        }
        if let (Some(o), Some(t)) = (self.total_s_ours, self.total_s_theirs) {
            writeln!(
                f,
                "total time (s), median: ours {:.3}, theirs {:.3}",
                o.median, t.median
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_anchor_files_name_the_problem() {
        let dir = std::env::temp_dir().join(format!("macc-anchors-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.csv");
        std::fs::write(&p, "structure,status,makespan\nx,SUCCESS,3\n").unwrap();
        let e = read_anchors(&p).unwrap_err().to_string();
        assert!(
            e.ends_with("a.csv: no `sum_of_costs` column in the header"),
            "{e}"
        );
        std::fs::write(
            &p,
            "structure,status,makespan,sum_of_costs,t_total_s\nx,SUCCESS,3,ten,1.5\n",
        )
        .unwrap();
        let e = read_anchors(&p).unwrap_err().to_string();
        assert!(
            e.ends_with("line 2: `ten` in column `sum_of_costs` is not a number"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
