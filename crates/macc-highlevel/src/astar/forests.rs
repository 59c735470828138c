//! The reachability forests of the A* core's states: cached for the most recent states, and
//! updated incrementally from the nearest cached ancestor (see [`crate::reach`]).

use super::{Forests, Search};
use crate::reach::ReachForest;
use macc_world::Cell;
use std::rc::Rc;

impl Search<'_> {
    /// The forests of a state, from the cache, or updated from the nearest cached ancestor.
    pub(super) fn forests(&mut self, id: u32) -> Forests {
        if let Some(f) = self.forest_cache.get(&id) {
            return f.clone();
        }
        let mut chain = vec![id];
        let mut base: Option<Forests> = None;
        let mut cur = id;
        while self.nodes[cur as usize].action.is_some() {
            cur = self.nodes[cur as usize].parent;
            if let Some(f) = self.forest_cache.get(&cur) {
                base = Some(f.clone());
                break;
            }
            chain.push(cur);
        }
        let mut forests = match base {
            Some(f) => f,
            None => {
                // `cur` is the root (no action): the empty world.
                let root = chain.pop().expect("chain ends at the root");
                let occ = self.occupancy(self.key(root));
                self.stats.forests_from_scratch += 1;
                let f: Forests = Rc::new(
                    self.problem
                        .carries
                        .iter()
                        .map(|&c| ReachForest::from_scratch(&occ, c))
                        .collect(),
                );
                self.remember(root, f.clone());
                f
            }
        };
        while let Some(next) = chain.pop() {
            let action = self.nodes[next as usize]
                .action
                .expect("non-root nodes have actions");
            let occ = self.occupancy(self.key(next));
            let changed: Vec<Cell> = action.block().cells().collect();
            self.stats.forest_updates += 1;
            let updated: Vec<ReachForest> = forests
                .iter()
                .map(|f| f.updated(&occ, &changed, &mut self.scratch))
                .collect();
            forests = Rc::new(updated);
            self.remember(next, forests.clone());
        }
        forests
    }

    pub(super) fn remember(&mut self, id: u32, forests: Forests) {
        if self.options.forest_cache == 0 {
            return;
        }
        while self.forest_order.len() >= self.options.forest_cache {
            if let Some(old) = self.forest_order.pop_front() {
                self.forest_cache.remove(&old);
            }
        }
        self.forest_cache.insert(id, forests);
        self.forest_order.push_back(id);
    }
}
