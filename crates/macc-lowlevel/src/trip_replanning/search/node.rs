//! The states of the trip search and its packed queue keys.

use super::*;

/// A search state: the time, then 0 at the depot or pose index + 1, and whether the block action
/// is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) struct Node {
    pub(super) t: Time,
    pub(super) pose: u32,
    pub(super) done: bool,
}

/// A queue entry of [`replan_trip`]'s search: (f = (end, action step, cost), later time
/// first, g, node) packed into two integers whose order is that tuple's, so that the heap
/// compares two words instead of nine fields. Times must be below [`QueueKey::MAX_TIME`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct QueueKey(u128, u64);

impl QueueKey {
    const BITS: u32 = 21;
    const MASK: u128 = (1 << Self::BITS) - 1;
    /// Every time and cost of a key is below this.
    pub(super) const MAX_TIME: Time = 1 << (Self::BITS - 1);

    pub(super) fn new(f: [Time; 3], g: (Time, Time), n: Node) -> Self {
        let later_first = Self::MASK - u128::from(n.t);
        let fields = [f[0], f[1], f[2]].map(u128::from);
        let hi = fields[0] << (5 * Self::BITS)
            | fields[1] << (4 * Self::BITS)
            | fields[2] << (3 * Self::BITS)
            | later_first << (2 * Self::BITS)
            | u128::from(g.0) << Self::BITS
            | u128::from(g.1);
        QueueKey(hi, u64::from(n.pose) << 1 | u64::from(n.done))
    }

    pub(super) fn get(self) -> ([Time; 3], (Time, Time), Node) {
        let field = |k: u32| ((self.0 >> (k * Self::BITS)) & Self::MASK) as Time;
        let node = Node {
            t: Self::MASK as Time - field(2),
            pose: (self.1 >> 1) as u32,
            done: self.1 & 1 == 1,
        };
        ([field(5), field(4), field(3)], (field(1), field(0)), node)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed queue keys order as the tuples they pack, and give them back.
    #[test]
    fn queue_keys_order_as_their_tuples() {
        let mut next = crate::test_rng(0x2545_f491_4f6c_dd1d);
        let mut keys = Vec::new();
        for _ in 0..2000 {
            // Small ranges, so that many keys tie on their first fields.
            let f = [next(4), next(4), next(4)];
            let g = (next(3), next(3));
            let n = Node {
                t: [0, 1, QueueKey::MAX_TIME - 1][next(3) as usize],
                pose: next(3) as u32,
                done: next(2) == 1,
            };
            let key = QueueKey::new(f, g, n);
            assert_eq!(key.get(), (f, g, n));
            keys.push(((f[0], f[1], f[2], Reverse(n.t), g, n), key));
        }
        for (a, ka) in &keys[..200] {
            for (b, kb) in &keys {
                assert_eq!(a.cmp(b), ka.cmp(kb), "{a:?} {b:?}");
            }
        }
    }
}
