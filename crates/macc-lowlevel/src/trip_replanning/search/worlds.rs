//! The worlds of a trip's steps, with its own block action done or not, the distinct ones
//! among them, and the poses' legality in each, worked out when first asked.

use super::*;

/// The occupancy at each step of the trip, given whether its own block action is done by
/// then: the plan's world, or where the action's step may differ from the old one (steps
/// `lo + 1 ..= hi`; none when it stays) that world with the own change turned over.
pub(super) struct TripWorlds<'p> {
    normal: &'p [Occupancy],
    toggled: Vec<Occupancy>,
    lo: Time,
    big_t: Time,
    /// The worlds asked for are those of steps up to `tmax + 1`.
    pub(super) n_times: usize,
}

impl<'p> TripWorlds<'p> {
    pub(super) fn new(rp: &'p Replay, s: &TripSetting) -> Self {
        let normal: &[Occupancy] = &rp.worlds;
        let last = normal.len() - 1;
        let toggled: Vec<Occupancy> = (s.lo as usize + 1..=s.hi as usize)
            .map(|t| {
                let mut x = normal[t.min(last)].clone();
                if t as Time <= s.big_t {
                    s.own.apply_to(&mut x);
                } else {
                    match s.own {
                        BlockAction::Add(b) => x.set_block(&b, false),
                        BlockAction::Remove(b) => x.set_block(&b, true),
                    }
                }
                x
            })
            .collect();
        TripWorlds {
            normal,
            toggled,
            lo: s.lo,
            big_t: s.big_t,
            n_times: s.tmax as usize + 2,
        }
    }

    /// The plan's world at step `t`.
    pub(super) fn normal(&self, t: usize) -> &Occupancy {
        &self.normal[t.min(self.normal.len() - 1)]
    }

    /// The worlds with the own change turned over.
    pub(super) fn toggled(&self) -> &[Occupancy] {
        &self.toggled
    }

    /// The world at step `t` when the own block action is done (`done`) or not.
    pub(super) fn at(&self, t: Time, done: bool) -> &Occupancy {
        let t = (t as usize).min(self.n_times - 1);
        if (t as Time <= self.big_t) == done
            && let Some(x) = self.toggled.get(t.wrapping_sub(self.lo as usize + 1))
        {
            x
        } else {
            self.normal(t)
        }
    }
}

/// The distinct worlds of the trip's steps (equal neighbours, and both sides of `done` where
/// the own change does not matter, share one), so that a pose's legality is checked once per
/// world.
pub(super) struct WorldIds<'w> {
    pub(super) worlds: Vec<&'w Occupancy>,
    /// `world_id[t - a][done]`.
    world_id: Vec<[usize; 2]>,
    /// Per step of the trip and done or not: whether the world after it has the same cells.
    same_next: Vec<[bool; 2]>,
    a: Time,
    n_times: usize,
}

impl<'w> WorldIds<'w> {
    pub(super) fn new(w: &'w TripWorlds<'_>, s: &TripSetting) -> Self {
        let (a, tmax, n_times) = (s.a, s.tmax, w.n_times);
        let same_next: Vec<[bool; 2]> = (a..=tmax)
            .map(|t| [false, true].map(|done| w.at(t, done) == w.at(t + 1, done)))
            .collect();
        let mut worlds: Vec<&Occupancy> = Vec::new();
        let mut world_id: Vec<[usize; 2]> = Vec::with_capacity(n_times - a as usize);
        for t in a..n_times as Time {
            let mut ids = [0; 2];
            for done in [false, true] {
                let x = w.at(t, done);
                let d = usize::from(done);
                ids[d] = if done && std::ptr::eq(x, w.at(t, false)) {
                    ids[0]
                } else if t > a && t <= tmax + 1 && same_next[(t - 1 - a) as usize][d] {
                    world_id[(t - 1 - a) as usize][d]
                } else {
                    worlds.push(x);
                    worlds.len() - 1
                };
            }
            world_id.push(ids);
        }
        WorldIds {
            worlds,
            world_id,
            same_next,
            a,
            n_times,
        }
    }

    /// How many distinct worlds there are.
    pub(super) fn len(&self) -> usize {
        self.worlds.len()
    }

    /// The id of the world at step `t`, own action done or not.
    pub(super) fn id_of(&self, t: Time, done: bool) -> usize {
        self.world_id[(t.min(self.n_times as Time - 1) - self.a) as usize][usize::from(done)]
    }

    /// Whether the world after step `t` has the same cells as the one before it.
    pub(super) fn same_next(&self, t: Time, done: bool) -> bool {
        self.same_next[(t - self.a) as usize][usize::from(done)]
    }
}

/// Per distinct world, lazily: whether each pose is legal with the carry before or after the
/// own block action (0 unknown, 1 legal, 2 not, per (done, pose index)).
pub(super) struct LegalMemo {
    tables: Vec<Vec<u8>>,
    pose_count: usize,
    dims: macc_world::Dims,
    carry: [macc_world::Carry; 2],
}

impl LegalMemo {
    pub(super) fn new(dims: macc_world::Dims, s: &TripSetting, worlds: usize) -> Self {
        LegalMemo {
            tables: vec![Vec::new(); worlds],
            pose_count: dims.cell_count() * 2,
            dims,
            carry: [s.carry(false), s.carry(true)],
        }
    }

    /// Whether `pose` is legal in world `id` of `worlds`, own action done or not.
    pub(super) fn legal(
        &mut self,
        worlds: &[&Occupancy],
        id: usize,
        done: bool,
        pose: Pose,
    ) -> bool {
        let Some(i) = pose.index(self.dims) else {
            return false;
        };
        let table = &mut self.tables[id];
        if table.is_empty() {
            table.resize(2 * self.pose_count, 0);
        }
        let k = usize::from(done) * self.pose_count + i;
        if table[k] == 0 {
            let carry = self.carry[usize::from(done)];
            table[k] = if legality(worlds[id], pose, carry).is_ok() {
                1
            } else {
                2
            };
        }
        table[k] == 1
    }
}
