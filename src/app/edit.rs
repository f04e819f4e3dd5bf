//! Map edits with undo and redo: every committed edit pushes the map as it
//! was, so nothing a user built is ever lost to a bad drag.

use glam::DVec3;

use crate::planning::{Map, Obstacle};

/// What is selected in the 3D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Obstacle by index.
    Obstacle(usize),
    /// The hold (pick-up) point.
    Hold,
    /// The release point.
    Release,
}

/// Undo and redo stacks of whole maps (maps are a few hundred bytes).
#[derive(Clone, Debug, Default)]
pub struct EditHistory {
    undo: Vec<Map>,
    redo: Vec<Map>,
}

/// Most edits remembered.
const MAX_UNDO: usize = 200;

impl EditHistory {
    /// Records `before` as the state to return to; clears the redo stack.
    pub fn record(&mut self, before: Map) {
        if self.undo.last() == Some(&before) {
            return;
        }
        self.undo.push(before);
        if self.undo.len() > MAX_UNDO {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// The map before the last edit, swapping `current` onto the redo stack.
    pub fn undo(&mut self, current: &Map) -> Option<Map> {
        let prev = self.undo.pop()?;
        self.redo.push(current.clone());
        Some(prev)
    }

    /// The map undone last, swapping `current` back onto the undo stack.
    pub fn redo(&mut self, current: &Map) -> Option<Map> {
        let next = self.redo.pop()?;
        self.undo.push(current.clone());
        Some(next)
    }

    /// True when there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// True when there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

/// The position of a selected item (m).
pub fn selection_position(map: &Map, sel: Selection) -> Option<DVec3> {
    match sel {
        Selection::Obstacle(i) => map.obstacles.get(i).map(|o| o.center_m),
        Selection::Hold => Some(map.mission.hold_m),
        Selection::Release => Some(map.mission.release_m),
    }
}

/// Moves a selected item to `pos_m`, kept inside the map bounds (points on the ground stay at z >= 0).
pub fn move_selection(map: &mut Map, sel: Selection, pos_m: DVec3) {
    let p = pos_m.clamp(map.bounds.min_m, map.bounds.max_m);
    match sel {
        Selection::Obstacle(i) => {
            if let Some(o) = map.obstacles.get_mut(i) {
                o.center_m = p;
            }
        }
        Selection::Hold => map.mission.hold_m = p,
        Selection::Release => map.mission.release_m = p,
    }
}

/// Adds an obstacle of radius 1 m in the middle of the bounds; returns its index.
pub fn add_obstacle(map: &mut Map) -> usize {
    let c = 0.5 * (map.bounds.min_m + map.bounds.max_m);
    map.obstacles.push(Obstacle {
        center_m: c,
        radius_m: 1.0,
    });
    map.obstacles.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> Map {
        Map::builtin(1, 0.3).unwrap()
    }

    #[test]
    fn undo_and_redo_restore_each_state() {
        let original = map();
        let mut h = EditHistory::default();
        let mut m = original.clone();
        h.record(m.clone());
        move_selection(&mut m, Selection::Obstacle(0), DVec3::new(1.0, 2.0, 3.0));
        let moved = m.clone();
        let back = h.undo(&m).unwrap();
        assert_eq!(back, original);
        assert!(h.can_redo());
        let again = h.redo(&back).unwrap();
        assert_eq!(again, moved);
        assert!(h.redo(&again).is_none());
    }

    #[test]
    fn moves_stay_inside_bounds() {
        let mut m = map();
        move_selection(&mut m, Selection::Hold, DVec3::splat(1e9));
        assert_eq!(m.mission.hold_m, m.bounds.max_m);
    }
}
