//! How the total time budget of one [`crate::solve`] is split between the stages: the high
//! level's hard limit, the share a large goal's high level may spend improving its first
//! sequence, and the low level's share of what is left.

use std::time::Duration;

/// The high level's share of the total time budget: all but a tenth, so that a high level that
/// uses its whole budget still leaves the low level time to plan (its median is a fraction of a
/// second; without a reserve, a loaded machine lost structures the high level had solved).
pub fn high_level_time(total: Duration) -> Duration {
    total.mul_f64(0.9)
}

/// How long the high level of a large goal (40 blocks or more) may look for a sequence shorter
/// than its first one (`macc_highlevel::SearchOptions::large_goal_improvement`): a quarter of
/// the total. Its first sequence comes within seconds, while the interface and the low level
/// of a 100-block structure take tens of seconds (every task a trip of its own, planned round by
/// round and then post-optimised); a high level that used its whole share left them too little.
pub fn large_goal_improvement_time(total: Duration) -> Duration {
    total.mul_f64(0.25)
}

/// The low level's share of what the earlier stages left: all but a twentieth, kept for the
/// independent validation that follows it (on 30x30 heightmaps a replay of the plan takes 1-2 s,
/// and without the reserve a run overran `--time-limit` by that much).
pub fn low_level_time(remaining: Duration) -> Duration {
    remaining.mul_f64(0.95)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shares_leave_the_later_stages_their_time() {
        let total = Duration::from_secs(60);
        assert_eq!(high_level_time(total), Duration::from_secs(54));
        assert_eq!(large_goal_improvement_time(total), Duration::from_secs(15));
        assert!(large_goal_improvement_time(total) < high_level_time(total));
        assert_eq!(
            low_level_time(Duration::from_secs(20)),
            Duration::from_secs(19)
        );
    }
}
