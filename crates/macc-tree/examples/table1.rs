//! Reproduces Table 1 of Kumar, Jung & Koenig (2014) on our own random matrices and prints it as
//! markdown beside the paper's figures.
//!
//! ```text
//! CARGO_TARGET_DIR=/work/targets/tree cargo run --release -p macc-tree --example table1
//! # options: --iterations N (local-search budget, default 200000), --seed S (default 2014),
//! #          --trials T (default 5), --t0 X / --t1 X (annealing temperatures, default 2 / 0.05)
//! #          --groups G: instead, G disjoint groups of 5 matrices per level for the paper's four
//! #          methods, and how the groups' medians spread around the paper's figures
//! #          --empty exact|independent: exactly p% empty cells (default) or each cell empty with
//! #          probability p
//! ```
//!
//! Deterministic: the matrices and the search depend only on the seed and the budget.

use std::time::Instant;

use macc_tree::experiment::{EmptyCells, TableRow, TableSettings, median, run_table};
use macc_tree::{SearchOptions, TreeMethod};

/// The paper's Table 1 (medians of additions + removals): %empty, TBT, RBR, MST, RMST.
const PAPER: [(u32, [u64; 4]); 9] = [
    (10, [7537, 4139, 1799, 1701]),
    (20, [6977, 3691, 1627, 1581]),
    (30, [6332, 3712, 2226, 1948]),
    (40, [5712, 3760, 1968, 1806]),
    (50, [4106, 3138, 1852, 1632]),
    (60, [3452, 3108, 1964, 1530]),
    (70, [2751, 2445, 1691, 1299]),
    (80, [1583, 1465, 1159, 773]),
    (90, [812, 812, 770, 552]),
];

fn main() {
    let mut settings = TableSettings {
        search: SearchOptions {
            iterations: 200_000,
            ..SearchOptions::default()
        },
        ..TableSettings::default()
    };
    let mut groups = None;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args.next().unwrap_or_default();
        if flag == "--empty" {
            settings.empty_cells = match value.as_str() {
                "exact" => EmptyCells::Exact,
                "independent" => EmptyCells::Independent,
                _ => {
                    eprintln!("--empty takes exact or independent");
                    std::process::exit(2);
                }
            };
            continue;
        }
        let Ok(real) = value.parse::<f64>() else {
            eprintln!(
                "usage: table1 [--iterations N] [--seed S] [--trials T] [--t0 X] [--t1 X] [--groups G] [--empty exact|independent]"
            );
            std::process::exit(2);
        };
        let number = real as u64;
        match flag.as_str() {
            "--t0" => settings.search.initial_temperature = real,
            "--t1" => settings.search.final_temperature = real,
            "--iterations" => settings.search.iterations = number,
            "--seed" => settings.seed = number,
            "--trials" => settings.trials = number as u32,
            "--groups" => groups = Some(number.max(1) as u32),
            _ => {
                eprintln!("unknown option {flag}");
                std::process::exit(2);
            }
        }
    }
    let started = Instant::now();
    if let Some(groups) = groups {
        settings.trials = 5 * groups;
        settings.methods = TreeMethod::ALL[..4].to_vec();
    }
    let rows = match run_table(&settings) {
        Ok(rows) => rows,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    if let Some(groups) = groups {
        print_spread(&rows, groups, settings.seed, settings.empty_cells);
        eprintln!("elapsed: {:.1} s", started.elapsed().as_secs_f64());
        return;
    }
    println!(
        "10×10, heights 1..={}, {} trials per row, medians of additions + removals; seed {}, search {} iterations from RMST. Paper's figures in parentheses.\n",
        settings.max_height, settings.trials, settings.seed, settings.search.iterations
    );
    println!(
        "| %Empty | TBT (paper) | RBR (paper) | MST (paper) | RMST (paper) | Search | Search vs RMST |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    let mut all_valid = true;
    let mut sums = [0u64; 5];
    for row in &rows {
        all_valid &= row.all_valid;
        let paper = PAPER
            .iter()
            .find(|(p, _)| *p == row.empty_percent)
            .map(|(_, v)| *v);
        let m = &row.medians;
        let cell = |i: usize| match paper {
            Some(p) => format!("{} ({})", m[i], p[i]),
            None => m[i].to_string(),
        };
        for (s, v) in sums.iter_mut().zip(m) {
            *s += v;
        }
        let gain = 100.0 * (m[3] as f64 - m[4] as f64) / m[3].max(1) as f64;
        println!(
            "| {} | {} | {} | {} | {} | {} | −{gain:.1}% |",
            row.empty_percent,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            m[4]
        );
    }
    let paper_sums: Vec<u64> = (0..4)
        .map(|i| PAPER.iter().map(|(_, v)| v[i]).sum())
        .collect();
    let gain = 100.0 * (sums[3] as f64 - sums[4] as f64) / sums[3].max(1) as f64;
    println!(
        "| sum | {} ({}) | {} ({}) | {} ({}) | {} ({}) | {} | −{gain:.1}% |",
        sums[0],
        paper_sums[0],
        sums[1],
        paper_sums[1],
        sums[2],
        paper_sums[2],
        sums[3],
        paper_sums[3],
        sums[4]
    );
    println!("\nEvery plan passed the independent checker: {all_valid}");
    eprintln!("elapsed: {:.1} s", started.elapsed().as_secs_f64());
    if !all_valid {
        std::process::exit(1);
    }
}

/// For each level and method: the median over all matrices, the 10th and 90th percentiles of the
/// medians of disjoint groups of 5 matrices (what a 5-trial table like the paper's can show), and
/// the share of those group medians at or below the paper's figure.
fn print_spread(rows: &[TableRow], groups: u32, seed: u64, empty: EmptyCells) {
    println!(
        "{groups} groups of 5 matrices per level (seed {seed}, empty cells {empty:?}); per method: median of all \
         matrices, 10th..90th percentile of the groups' medians, share of groups with a median at \
         or below the paper's figure (after the comma).\n"
    );
    println!("| %Empty | TBT | RBR | MST | RMST |");
    println!("|---:|---|---|---|---|");
    for row in rows {
        let paper = PAPER
            .iter()
            .find(|(p, _)| *p == row.empty_percent)
            .map(|(_, v)| *v);
        let cells: Vec<String> = row
            .trials
            .iter()
            .enumerate()
            .map(|(i, values)| {
                let mut medians: Vec<u64> = values.chunks_exact(5).map(median).collect();
                medians.sort_unstable();
                let at = |q: usize| medians[(q * (medians.len() - 1)) / 100];
                let share = paper.map_or(String::new(), |p| {
                    let below = medians.iter().filter(|&&m| m <= p[i]).count();
                    format!(
                        ", {:.0}% ≤ {}",
                        100.0 * below as f64 / medians.len() as f64,
                        p[i]
                    )
                });
                format!("{} [{}..{}{share}]", median(values), at(10), at(90))
            })
            .collect();
        println!("| {} | {} |", row.empty_percent, cells.join(" | "));
    }
}
