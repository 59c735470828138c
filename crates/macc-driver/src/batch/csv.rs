//! The CSV form of a batch's reports: one header, one row per structure.

use crate::report::{SolveReport, Stage};

/// The CSV header; [`csv_row`] writes the matching rows.
pub const CSV_HEADER: &str = "scenario,status,stage,reason,world,goal_blocks,robots_used,abstract_actions,\
scaffold_blocks,sum_of_costs,makespan,soc_lower_bound,valid,t_high_level_s,t_interface_s,\
t_low_level_s,t_validation_s,t_total_s,rounds,largest_round,critical_path,robots,high_level,\
high_level_expanded,rounds_cbs,rounds_prioritized,rounds_sequential";

/// One CSV row (no newline); empty cells for `null`.
pub fn csv_row(r: &SolveReport) -> String {
    fn opt<T: ToString>(v: Option<T>) -> String {
        v.map(|v| v.to_string()).unwrap_or_default()
    }
    fn secs(v: Option<f64>) -> String {
        v.map(|v| format!("{v:.6}")).unwrap_or_default()
    }
    fn quote(s: &str) -> String {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.to_string()
        }
    }
    [
        quote(&r.scenario),
        r.status.name().to_string(),
        opt(r.stage.map(Stage::name)),
        quote(r.reason.as_deref().unwrap_or("")),
        opt(r.world.map(|[x, y, z]| format!("{x}x{y}x{z}"))),
        opt(r.goal_blocks),
        opt(r.robots_used),
        opt(r.abstract_actions),
        opt(r.scaffold_blocks),
        opt(r.sum_of_costs),
        opt(r.makespan),
        opt(r.soc_lower_bound),
        opt(r.valid),
        secs(r.time_s.high_level),
        secs(r.time_s.interface),
        secs(r.time_s.low_level),
        secs(r.time_s.validation),
        secs(Some(r.time_s.total)),
        opt(r.rounds),
        opt(r.largest_round),
        opt(r.critical_path),
        quote(&r.robots),
        quote(&r.high_level),
        opt(r.high_level_expanded),
        opt(r.rounds_cbs),
        opt(r.rounds_prioritized),
        opt(r.rounds_sequential),
    ]
    .join(",")
}
