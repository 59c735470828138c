//! The cells a re-planned trip must keep off at each step: those the other robots sweep, as
//! the [`Reserve`] of the search says.

use super::*;

/// The other robots' swept cells per step, as a re-planned trip sees them.
pub(super) struct Reserved<'a> {
    rp: &'a Replay,
    robot: usize,
    enter: usize,
    exit: usize,
    reserve: Reserve<'a>,
}

impl<'a> Reserved<'a> {
    pub(super) fn new(rp: &'a Replay, s: &TripSetting, reserve: Reserve<'a>) -> Self {
        Reserved {
            rp,
            robot: s.robot,
            enter: s.trip.enter,
            exit: s.trip.exit,
            reserve,
        }
    }

    /// The trip's own swept cells in step `t` (no two robots sweep one cell in one step of a
    /// valid plan, so in one these are nobody else's).
    fn own_swept(&self, t: usize) -> &[usize] {
        if (self.enter..=self.exit).contains(&t) {
            &self.rp.swept[self.robot][t]
        } else {
            &[]
        }
    }

    /// Whether cell index `c` is reserved in step `t`.
    pub(super) fn at(&self, t: usize, c: usize) -> bool {
        let rp = self.rp;
        let r = self.robot;
        match self.reserve {
            Reserve::Nobody => false,
            Reserve::Others => rp.swept_by_any(t, c) && !self.own_swept(t).contains(&c),
            Reserve::Except(trips) => {
                rp.swept_by_any(t, c)
                    && !self.own_swept(t).contains(&c)
                    && !trips
                        .iter()
                        .any(|s| s.covers(t) && rp.swept[s.robot][t].contains(&c))
            }
            Reserve::ExactExcept(trips) => {
                rp.swept_by_any(t, c)
                    && rp.swept.iter().enumerate().any(|(rr, sw)| {
                        rr != r
                            && sw.get(t).is_some_and(|x| x.contains(&c))
                            && !trips.iter().any(|s| s.robot == rr && s.covers(t))
                    })
            }
            Reserve::Exact => {
                rp.swept_by_any(t, c)
                    && (!self.own_swept(t).contains(&c)
                        || rp
                            .swept
                            .iter()
                            .enumerate()
                            .any(|(rr, sw)| rr != r && sw.get(t).is_some_and(|x| x.contains(&c))))
            }
        }
    }
}
