//! The committed world of the prioritized low level: heights over time, swept columns per
//! step, each column's last visit and last block action.

use crate::heights::Columns;

/// The committed world: heights over time, swept columns per step, last visits and actions.
#[derive(Clone)]
pub(super) struct Timeline<'a> {
    pub(super) cols: &'a Columns,
    words: usize,
    pub(super) initial: Vec<u8>,
    /// Per column: `(step, height after the step)`, in step order.
    pub(super) changes: Vec<Vec<(u32, u8)>>,
    /// Per step: bitset of the columns swept by committed robots.
    swept: Vec<Vec<u64>>,
    pub(super) last_visit: Vec<Option<u32>>,
    pub(super) last_action: Vec<Option<u32>>,
    /// The last time any committed robot is in the world, or acts.
    pub(super) horizon: u32,
    /// Per column: the time from which a committed robot waits there for good (its return not
    /// planned yet): the column counts as swept from then on and takes no block action.
    pub(super) parked: Vec<Option<u32>>,
}

impl<'a> Timeline<'a> {
    pub(super) fn new(cols: &'a Columns, initial: Vec<u8>) -> Self {
        let n = cols.len();
        Self {
            cols,
            words: n.div_ceil(64),
            initial,
            changes: vec![Vec::new(); n],
            swept: Vec::new(),
            last_visit: vec![None; n],
            last_action: vec![None; n],
            horizon: 0,
            parked: vec![None; n],
        }
    }

    /// Height of column `c` at time `t` (after the actions of steps `< t`).
    pub(super) fn height(&self, c: usize, t: u32) -> u8 {
        let mut h = self.initial[c];
        for &(step, after) in &self.changes[c] {
            if step < t {
                h = after;
            } else {
                break;
            }
        }
        h
    }

    pub(super) fn is_swept(&self, step: u32, c: usize) -> bool {
        self.parked[c].is_some_and(|from| step >= from)
            || self
                .swept
                .get(step as usize)
                .is_some_and(|w| w[c >> 6] >> (c & 63) & 1 == 1)
    }

    /// Whether no committed robot or block action touches column `c` at step `t` or later.
    pub(super) fn free_from(&self, c: usize, t: u32) -> bool {
        self.parked[c].is_none()
            && (t as usize..self.swept.len()).all(|step| !self.is_swept(step as u32, c))
    }

    /// The heights after every committed block action.
    pub(super) fn final_heights(&self) -> Vec<u8> {
        (0..self.initial.len())
            .map(|c| self.changes[c].last().map_or(self.initial[c], |&(_, h)| h))
            .collect()
    }

    pub(super) fn sweep(&mut self, step: u32, c: usize) {
        let step = step as usize;
        if self.swept.len() <= step {
            self.swept.resize(step + 1, vec![0; self.words]);
        }
        self.swept[step][c >> 6] |= 1 << (c & 63);
    }
}
