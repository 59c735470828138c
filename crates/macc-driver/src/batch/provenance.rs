//! Where a batch's JSON lines come from: the build (macc version, git commit), the options that
//! change results, the threads, the shard, the machine and the start time. Every line of a
//! `macc batch --out` file carries it under `provenance`, so a file (or any line cut from it)
//! explains itself, and `macc report` can refuse to merge runs whose options differ.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::{SystemTime, UNIX_EPOCH};

/// The build of this library: its version and, when it was built from a git checkout, the
/// commit and whether tracked files differed from it (`build.rs` asks git at build time).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Build {
    /// The crate version (`CARGO_PKG_VERSION`).
    pub version: &'static str,
    /// The git commit the build was made from, when built from a checkout.
    pub commit: Option<&'static str>,
    /// Whether tracked files differed from that commit at build time.
    pub modified: Option<bool>,
}

impl Build {
    /// The build this code was compiled in.
    pub fn current() -> Build {
        Build {
            version: env!("CARGO_PKG_VERSION"),
            commit: option_env!("MACC_GIT_COMMIT"),
            modified: option_env!("MACC_GIT_MODIFIED").map(|m| m == "true"),
        }
    }
}

/// The provenance of a batch's lines (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The macc version.
    pub macc: String,
    /// The git commit macc was built from; `null` when it was not built in a checkout.
    pub commit: Option<String>,
    /// Whether tracked files of that checkout differed from the commit at build time.
    pub modified: Option<bool>,
    /// The options that change results, by their command-line names (`time_limit`,
    /// `heuristic`, …), as the caller gave them. Two runs whose options are equal give the same
    /// per-structure results.
    pub options: BTreeMap<String, serde_json::Value>,
    /// Worker threads (results do not depend on them; times do).
    pub jobs: usize,
    /// `--shard K/N`, when the run was one shard of a suite.
    pub shard: Option<String>,
    /// The machine's host name, when it can be read.
    pub host: Option<String>,
    /// When the run started: UTC, `YYYY-MM-DDTHH:MM:SSZ`.
    pub started: String,
}

impl Provenance {
    /// The provenance of a run starting now in this build, on this machine.
    pub fn now(
        options: BTreeMap<String, serde_json::Value>,
        jobs: usize,
        shard: Option<String>,
    ) -> Provenance {
        let build = Build::current();
        Provenance {
            macc: build.version.to_string(),
            commit: build.commit.map(str::to_string),
            modified: build.modified,
            options,
            jobs,
            shard,
            host: host_name(),
            started: utc_now(),
        }
    }

    /// One line for people: version, commit, options (those that are on), threads, shard,
    /// host, start.
    pub fn describe(&self) -> String {
        let commit = match (&self.commit, self.modified) {
            (Some(c), Some(true)) => format!("commit {} with local changes", short(c)),
            (Some(c), _) => format!("commit {}", short(c)),
            (None, _) => "no git commit".to_string(),
        };
        // Options that are off (null, false, an empty list) are left out of the line.
        let options: Vec<String> = self
            .options
            .iter()
            .filter(|(_, v)| {
                !matches!(v, serde_json::Value::Null | serde_json::Value::Bool(false))
                    && v.as_array().is_none_or(|a| !a.is_empty())
            })
            .map(|(k, v)| match v {
                serde_json::Value::String(s) => format!("{k}={s}"),
                v => format!("{k}={v}"),
            })
            .collect();
        let mut text = format!(
            "macc {} ({commit}); options: {}; {} threads",
            self.macc,
            options.join(" "),
            self.jobs
        );
        if let Some(shard) = &self.shard {
            text.push_str(&format!("; shard {shard}"));
        }
        if let Some(host) = &self.host {
            text.push_str(&format!("; on {host}"));
        }
        text.push_str(&format!("; started {}", self.started));
        text
    }
}

fn short(commit: &str) -> &str {
    commit.get(..12).unwrap_or(commit)
}

fn host_name() -> Option<String> {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())?;
    let name = name.trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// The current time, UTC, as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc_text(secs)
}

/// Seconds since 1970-01-01T00:00:00Z as `YYYY-MM-DDTHH:MM:SSZ` (proleptic Gregorian).
fn utc_text(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rest = secs % 86_400;
    let (year, month, day) = civil_date(days);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}

/// The calendar date of a day count since 1970-01-01. Counts in 400-year eras (146 097 days,
/// the Gregorian cycle) of years that start on 1 March, so that the leap day ends a year.
fn civil_date(days: i64) -> (i64, u32, u32) {
    let shifted = days + 719_468; // days from 0000-03-01 to 1970-01-01
    let era = shifted.div_euclid(146_097);
    let day_of_era = shifted.rem_euclid(146_097);
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = (day_of_year - (153 * month_from_march + 2) / 5 + 1) as u32;
    let month = if month_from_march < 10 {
        month_from_march + 3
    } else {
        month_from_march - 9
    } as u32;
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(utc_text(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc_text(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc_text(951_868_799), "2000-02-29T23:59:59Z");
        assert_eq!(utc_text(1_709_251_199), "2024-02-29T23:59:59Z");
        assert_eq!(utc_text(1_735_689_600), "2025-01-01T00:00:00Z");
        assert_eq!(utc_text(4_107_542_400), "2100-03-01T00:00:00Z");
    }

    #[test]
    fn description() {
        let mut options = BTreeMap::new();
        options.insert("heuristic".to_string(), serde_json::json!("staircase"));
        options.insert("time_limit".to_string(), serde_json::json!(60.0));
        let p = Provenance {
            macc: "0.1.0".into(),
            commit: Some("0123456789abcdef0123".into()),
            modified: Some(true),
            options,
            jobs: 2,
            shard: Some("1/3".into()),
            host: Some("node1".into()),
            started: "2025-01-01T00:00:00Z".into(),
        };
        assert_eq!(
            p.describe(),
            "macc 0.1.0 (commit 0123456789ab with local changes); options: heuristic=staircase \
             time_limit=60.0; 2 threads; shard 1/3; on node1; started 2025-01-01T00:00:00Z"
        );
    }
}
