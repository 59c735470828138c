//! `macc report RUN.jsonl...`: the JSON lines of one or more `macc batch --out` files (the
//! shards of a suite, say) merged into one result per structure, with the same summary as
//! `macc batch`, the runs' provenance, and optionally a CSV, an HTML page of plots, a comparison
//! with the published planner's figures (`--against`) and the structures of a suite that no run
//! covered (`--suite`). See `macc_driver::runs` for what merging refuses: a structure with two
//! different results, or runs whose options differ (exit 2, naming the structure).

use crate::error::CliError;
use clap::Args;
use macc_driver::batch::{CSV_HEADER, Summary, csv_row};
use macc_driver::runs::{self, anchors, page};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// JSON-lines files written by `macc batch --out`.
    #[arg(required = true, value_name = "RUN.jsonl")]
    pub runs: Vec<PathBuf>,
    /// Write the merged results as CSV (the columns of `macc batch --csv`), sorted by scenario.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Write one self-contained HTML page of plots.
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
    /// Compare with the published planner's measured figures (a CSV in the format of
    /// `anchors/published-planner-measured.csv`), structure by structure.
    #[arg(long, value_name = "ANCHORS.csv")]
    pub against: Option<PathBuf>,
    /// The suite the runs are of (folders or files, as for `macc batch`): list the structures
    /// no run covered, and exit 1 if there are any.
    #[arg(long, value_name = "DIR")]
    pub suite: Vec<PathBuf>,
}

pub fn run(args: ReportArgs) -> Result<(), CliError> {
    let mut files = Vec::new();
    for path in &args.runs {
        let file = runs::read_run(path)?;
        if !file.unreadable.is_empty() {
            let lines: Vec<String> = file.unreadable.iter().map(|n| n.to_string()).collect();
            eprintln!(
                "macc: warning: {}: line(s) {} are not reports; left out",
                path.display(),
                lines.join(", ")
            );
        }
        files.push(file);
    }
    let merged = runs::merge(&files)?;
    let lines: usize = files.iter().map(|f| f.reports.len()).sum();
    let mut text = String::new();
    let _ = writeln!(
        text,
        "runs: {} files, {lines} lines, {} structures ({} lines repeated a structure with the same results)",
        files.len(),
        merged.reports.len(),
        merged.repeated
    );
    for (p, n) in &merged.provenances {
        let _ = writeln!(text, "- {} ({n} lines)", p.describe());
    }
    if merged.without_provenance > 0 {
        let _ = writeln!(
            text,
            "- {} lines without provenance",
            merged.without_provenance
        );
    }
    let _ = write!(text, "{}", Summary::of(&merged.reports));
    let anchors = match &args.against {
        Some(path) => {
            let rows = anchors::read_anchors(path)?;
            let comparison = anchors::compare(&merged.reports, &rows);
            let _ = write!(text, "{comparison}");
            Some(rows)
        }
        None => None,
    };
    print!("{text}");
    if let Some(path) = &args.csv {
        let mut csv = format!("{CSV_HEADER}\n");
        for r in &merged.reports {
            csv.push_str(&csv_row(r));
            csv.push('\n');
        }
        std::fs::write(path, csv).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    if let Some(path) = &args.html {
        let title = args
            .runs
            .iter()
            .map(|p| {
                p.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            })
            .collect::<Vec<_>>()
            .join(", ");
        let html = page::render(
            &merged,
            page::PageInput {
                title: &title,
                summary: &text,
                anchors: anchors.as_deref(),
            },
        );
        std::fs::write(path, html).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    if !args.suite.is_empty() {
        let missing = runs::uncovered(&args.suite, &merged)?;
        if !missing.is_empty() {
            println!(
                "not covered by any run: {} structures: {}",
                missing.len(),
                missing.join(", ")
            );
            return Err(CliError::Negative(format!(
                "{} structures of the suite are not covered by any run",
                missing.len()
            )));
        }
        println!("every structure of the suite is covered");
    }
    Ok(())
}
