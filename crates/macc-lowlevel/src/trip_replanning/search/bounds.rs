//! The bounds of the trip search: relaxed distance fields (to the block's access locations,
//! back to the boundary) in the relaxed view of the trip's worlds, and the estimate of a
//! state's best end, block action step and cost to go.

use super::*;

/// The relaxed fields of one trip search and what the estimate needs from its setting.
pub(super) struct Bounds {
    /// Relaxed steps from each pose back to the depot, after the block action.
    d_back: Rc<Vec<u32>>,
    /// Relaxed steps from each pose to an access location, before it.
    d_acc: Rc<Vec<u32>>,
    /// The same from the depot (enter, then the field).
    d_acc_depot: u32,
    /// The fewest steps from an access location back to the depot.
    min_back: Time,
    lo: Time,
    hi: Time,
    tmax: Time,
    early: bool,
}

impl Bounds {
    /// The bounds of the trip of `s` in its worlds `w`; `None` if the relaxed view already
    /// shows that no trip exists.
    pub(super) fn new(
        dims: macc_world::Dims,
        w: &TripWorlds<'_>,
        s: &TripSetting,
        boundary: &[Pose],
    ) -> Option<Self> {
        // Relaxed view for the heuristics: surely filled at every time, possibly filled at some.
        let from = s.a as usize;
        let normal = (from..w.n_times).map(|t| w.normal(t));
        let view = relaxed_view(dims, normal.chain(w.toggled().iter()));
        let carry_before = s.own.carry_before();
        let carry_after = s.own.carry_after();
        let d_back = relaxed_field(
            dims,
            &view,
            carry_after,
            FieldFrom::Boundary(boundary),
            FieldUse::Alone,
        );
        let access = s.own_block.access_locations();
        let sources: Vec<usize> = access.iter().filter_map(|p| p.index(dims)).collect();
        let d_acc = relaxed_field(
            dims,
            &view,
            carry_before,
            FieldFrom::Poses(&sources, 0),
            FieldUse::Alone,
        );
        let min_back = access
            .iter()
            .filter_map(|p| p.index(dims))
            .map(|i| d_back[i])
            .min()
            .unwrap_or(INF);
        let d_acc_depot = boundary
            .iter()
            .filter(|p| view.legal(**p, carry_before))
            .filter_map(|p| {
                let d = d_acc[p.index(dims)?];
                (d != INF).then(|| d + 1)
            })
            .min()
            .unwrap_or(INF);
        if min_back == INF || d_acc_depot == INF {
            return None;
        }
        Some(Bounds {
            d_back,
            d_acc,
            d_acc_depot,
            min_back: min_back as Time,
            lo: s.lo,
            hi: s.hi,
            tmax: s.tmax,
            early: s.early,
        })
    }

    /// (primary, earliest action step if not done, cost-to-go): primary = the earliest possible
    /// return time; `None` = dead end.
    pub(super) fn estimate(&self, n: &Node) -> Option<(Time, Time, Time)> {
        let (end, act, hc) = match (n.pose, n.done) {
            (0, true) => (n.t, 0, 0),
            (p, true) => {
                let d = self.d_back[p as usize - 1];
                if d == INF {
                    return None;
                }
                (n.t + d as Time, 0, d as Time)
            }
            (p, false) => {
                let (d, depot) = if p == 0 {
                    (self.d_acc_depot, true)
                } else {
                    (self.d_acc[p as usize - 1], false)
                };
                if d == INF {
                    return None;
                }
                let act = (n.t + d as Time).max(self.lo);
                if act > self.hi {
                    return None;
                }
                let in_world = if depot { d as Time } else { act - n.t };
                (act + 1 + self.min_back, act, in_world + 1 + self.min_back)
            }
        };
        (end <= self.tmax).then_some((end, if self.early { act } else { 0 }, hc))
    }
}
