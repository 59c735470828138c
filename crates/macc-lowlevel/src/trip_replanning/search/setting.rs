//! The first step of re-planning a trip: the trip itself, the robot's free time around it, the
//! makespan of everything else, the objective the new trip must beat, and the window of steps
//! its block action may move to.

use super::*;

/// A trip to re-plan, in its plan.
pub(super) struct TripSetting {
    pub(super) robot: usize,
    pub(super) trip: Trip,
    /// The trip's block action, and its block.
    pub(super) own: BlockAction,
    pub(super) own_block: Block,
    /// The step of the block action in the plan.
    pub(super) big_t: Time,
    /// The robot is free from this step (after its previous trip) ...
    pub(super) a: Time,
    /// ... until its next trip enters, if it has one.
    pub(super) next_enter: Option<Time>,
    /// The makespan of everything else.
    pub(super) m_rest: Time,
    /// The objective to beat: (makespan, then for earlier actions the block action's step,
    /// then cost).
    pub(super) old_key: (Time, Time, Time),
    /// The new trip is back at the depot by this step.
    pub(super) tmax: Time,
    /// The steps `lo..=hi` the block action may be done in.
    pub(super) lo: Time,
    pub(super) hi: Time,
    /// [`Aim::EarlierActions`].
    pub(super) early: bool,
    /// [`ActionSteps::Movable`].
    pub(super) flexible: bool,
}

impl TripSetting {
    /// The setting of trip `trip` of the plan `robots` (replayed in `rp`), or what re-planning
    /// it gives without a search: nothing better (the trip is not a single block action's, or
    /// is as short as a trip to its block can be), or [`Replanned::TryFixed`] (its block action
    /// cannot move).
    pub(super) fn new(
        dims: macc_world::Dims,
        robots: &[Vec<Action>],
        rp: &Replay,
        TripRef { robot: r, trip: k }: TripRef,
        mode: Mode<'_>,
    ) -> Result<Self, Replanned> {
        let flexible = mode.steps == ActionSteps::Movable;
        let early = mode.aim == Aim::EarlierActions;
        let better_only = mode.accept == Accept::Better;
        let Some(trips) = trips_of(&robots[r]) else {
            return Err(Replanned::NotBetter);
        };
        let trip = trips[k].clone();
        if trip.acts.len() != 1 {
            return Err(Replanned::NotBetter);
        }
        let own = trip.action;
        let own_block = own.block();
        let big_t = trip.act as Time;
        let a = if k > 0 { trips[k - 1].exit + 1 } else { 0 } as Time;
        let next_enter = trips.get(k + 1).map(|t| t.enter as Time);
        let m_rest = robots
            .iter()
            .enumerate()
            .map(|(i, acts)| {
                if i != r || next_enter.is_some() {
                    trimmed_len(acts) as Time
                } else {
                    a
                }
            })
            .max()
            .unwrap_or(0);
        let old_end = trip.exit as Time + 1;
        let old_cost = (trip.exit - trip.enter + 1) as Time;
        let old_key = if better_only {
            (
                old_end.max(m_rest),
                if early { trip.act as Time } else { 0 },
                // In a boost for earlier actions only an earlier block action counts.
                if early && !matches!(mode.reserve, Reserve::Others) {
                    0
                } else {
                    old_cost
                },
            )
        } else {
            (Time::MAX, Time::MAX, Time::MAX)
        };
        let tmax = next_enter.unwrap_or(old_end.max(m_rest));
        // Off the makespan, a trip as short as any trip to this block can be is not improved
        // on (unless for an earlier action), whatever the other robots do: skip the searches.
        if better_only
            && !early
            && old_end <= m_rest
            && old_cost <= trip_lower_bound(dims, &own_block)
        {
            return Err(Replanned::NotBetter);
        }
        // The window of the block action's step.
        let (lo, hi) = if flexible {
            let own = |s: usize, rr: usize| rr == r && s == trip.act;
            let w = action_window(dims, rp, &own_block, big_t, (a + 1, tmax), own);
            if w == (big_t, big_t) {
                return Err(Replanned::TryFixed);
            }
            w
        } else {
            (big_t, big_t)
        };
        Ok(TripSetting {
            robot: r,
            trip,
            own,
            own_block,
            big_t,
            a,
            next_enter,
            m_rest,
            old_key,
            tmax,
            lo,
            hi,
            early,
            flexible,
        })
    }

    /// The robot's carry before (`false`) or after (`true`) the block action.
    pub(super) fn carry(&self, done: bool) -> macc_world::Carry {
        if done {
            self.own.carry_after()
        } else {
            self.own.carry_before()
        }
    }
}
