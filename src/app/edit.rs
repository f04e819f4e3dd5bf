//! Map edits with undo and redo: every committed edit pushes the map as it
//! was, so nothing a user built is ever lost to a bad drag.

use glam::{DVec2, DVec3};

use crate::planning::{Map, Obstacle};
use crate::world::{Building, Cylinder, NoFlyZone, SolidId};

/// What is selected in the 3D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Obstacle by index.
    Obstacle(usize),
    /// Cylinder by index (`cylinders[i]`).
    Cylinder(usize),
    /// Box by index (`boxes[i]`).
    Box(usize),
    /// No-fly zone by index (`no_fly[i]`).
    NoFly(usize),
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

impl Selection {
    /// The selection of a picked shape (the terrain is not one).
    pub fn of_shape(id: SolidId) -> Option<Self> {
        match id {
            SolidId::Obstacle(i) => Some(Self::Obstacle(i)),
            SolidId::Cylinder(i) => Some(Self::Cylinder(i)),
            SolidId::Box(i) => Some(Self::Box(i)),
            SolidId::NoFly(i) => Some(Self::NoFly(i)),
            SolidId::Terrain => None,
        }
    }
}

/// The position of a selected item (m): a cylinder's axis halfway up what
/// the view draws of it.
pub fn selection_position(map: &Map, sel: Selection) -> Option<DVec3> {
    match sel {
        Selection::Obstacle(i) => map.obstacles.get(i).map(|o| o.center_m),
        Selection::Cylinder(i) => map.cylinders.get(i).map(|c| {
            let top = c.top_m.unwrap_or(map.bounds.max_m.z);
            c.center_xy_m.extend(0.5 * (map.cylinder_bottom_m(c) + top))
        }),
        Selection::Box(i) => map.boxes.get(i).map(|b| b.center_m),
        Selection::NoFly(i) => {
            let z = map.no_fly.get(i)?;
            let ring = z.polygon_m("no_fly", map.geo.as_ref()).ok()?;
            let top = z.ceiling_m.unwrap_or(map.bounds.max_m.z).min(map.bounds.max_m.z);
            Some(corner_mean_m(&ring).extend(0.5 * (z.floor_m.max(map.bounds.min_m.z) + top)))
        }
        Selection::Hold => Some(map.mission.hold_m),
        Selection::Release => Some(map.mission.release_m),
    }
}

/// Moves a selected item to `pos_m`, kept inside the map bounds (points on
/// the ground stay at z >= 0). Cylinders and boxes move across the ground
/// only: a mast or a building keeps its footing.
pub fn move_selection(map: &mut Map, sel: Selection, pos_m: DVec3) {
    let p = pos_m.clamp(map.bounds.min_m, map.bounds.max_m);
    match sel {
        Selection::Obstacle(i) => {
            if let Some(o) = map.obstacles.get_mut(i) {
                o.center_m = p;
            }
        }
        Selection::Cylinder(i) => {
            if let Some(c) = map.cylinders.get_mut(i) {
                c.center_xy_m = p.truncate();
            }
        }
        Selection::Box(i) => {
            if let Some(b) = map.boxes.get_mut(i) {
                b.center_m = p.truncate().extend(b.center_m.z);
            }
        }
        Selection::NoFly(i) => {
            if let Some(at) = selection_position(map, sel) {
                let geo = map.geo;
                if let Some(z) = map.no_fly.get_mut(i) {
                    z.move_across(p.truncate() - at.truncate(), geo.as_ref());
                }
            }
        }
        Selection::Hold => map.mission.hold_m = p,
        Selection::Release => map.mission.release_m = p,
    }
}

/// The mean of a polygon's corners (m): where a zone is held to drag it.
fn corner_mean_m(ring: &[DVec2]) -> DVec2 {
    ring.iter().sum::<DVec2>() / ring.len().max(1) as f64
}

/// Adds a square no-fly zone in the middle of the bounds, a fifth of their
/// narrower side across, from the ground up with no ceiling; returns its index.
pub fn add_no_fly(map: &mut Map) -> usize {
    let (lo, hi) = (map.bounds.min_m.truncate(), map.bounds.max_m.truncate());
    let (c, half) = (0.5 * (lo + hi), 0.1 * (hi - lo).min_element().max(1.0));
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    map.no_fly.push(NoFlyZone {
        name: Some("new zone".into()),
        polygon_xy_m: Some(corners.iter().map(|&(x, y)| c + half * DVec2::new(x, y)).collect()),
        polygon_lat_lon_deg: None,
        floor_m: 0.0,
        ceiling_m: None,
    });
    map.no_fly.len() - 1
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

/// Adds a mast in the middle of the bounds: a radius of 0.5 m, standing on the ground, 60 % of the box's height tall; returns its index.
pub fn add_cylinder(map: &mut Map) -> usize {
    let center_xy_m = 0.5 * (map.bounds.min_m + map.bounds.max_m).truncate();
    let ground_m = map.ground_height_m(center_xy_m);
    let height_m = 0.6 * (map.bounds.max_m.z - ground_m.max(map.bounds.min_m.z)).max(1.0);
    map.cylinders.push(Cylinder {
        center_xy_m,
        radius_m: 0.5,
        bottom_m: None,
        top_m: Some(ground_m + height_m),
    });
    map.cylinders.len() - 1
}

/// Adds a 4 x 4 m building in the middle of the bounds, a third of the
/// box's height tall, on the ground; returns its index.
pub fn add_box(map: &mut Map) -> usize {
    let xy = 0.5 * (map.bounds.min_m + map.bounds.max_m).truncate();
    let ground_m = map.ground_height_m(xy);
    let half_height_m = (map.bounds.max_m.z - ground_m.max(map.bounds.min_m.z)).max(1.0) / 6.0;
    map.boxes.push(Building {
        center_m: xy.extend(ground_m + half_height_m),
        half_extents_m: DVec2::splat(2.0).extend(half_height_m),
        yaw_deg: 0.0,
    });
    map.boxes.len() - 1
}

/// Removes the selected obstacle, cylinder, box or no-fly zone; false when nothing was removed.
pub fn remove_selection(map: &mut Map, sel: Selection) -> bool {
    fn take<T>(v: &mut Vec<T>, i: usize) -> bool {
        let ok = i < v.len();
        if ok {
            v.remove(i);
        }
        ok
    }
    match sel {
        Selection::Obstacle(i) => take(&mut map.obstacles, i),
        Selection::Cylinder(i) => take(&mut map.cylinders, i),
        Selection::Box(i) => take(&mut map.boxes, i),
        Selection::NoFly(i) => take(&mut map.no_fly, i),
        Selection::Hold | Selection::Release => false,
    }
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
    fn masts_buildings_and_zones_are_added_on_the_ground_moved_across_it_and_removed() {
        let mut m = map();
        let c = add_cylinder(&mut m);
        let b = add_box(&mut m);
        assert!(m.validate(0.3).is_ok(), "{:?}", m.validate(0.3));
        assert_eq!(m.cylinder_bottom_m(&m.cylinders[c]), 0.0);
        let building = m.boxes[b];
        assert_eq!(building.center_m.z, building.half_extents_m.z, "stands on z = 0");
        let to = DVec3::new(3.0, 4.0, 17.0);
        move_selection(&mut m, Selection::Cylinder(c), to);
        move_selection(&mut m, Selection::Box(b), to);
        assert_eq!(m.cylinders[c].center_xy_m, DVec2::new(3.0, 4.0));
        assert_eq!(
            m.boxes[b].center_m,
            DVec3::new(3.0, 4.0, building.center_m.z),
            "keeps its footing"
        );
        let p = selection_position(&m, Selection::Cylinder(c)).unwrap();
        assert_eq!(p.truncate(), DVec2::new(3.0, 4.0));
        assert!(remove_selection(&mut m, Selection::Cylinder(c)) && m.cylinders.is_empty());
        assert!(remove_selection(&mut m, Selection::Box(b)) && m.boxes.is_empty());
        assert!(!remove_selection(&mut m, Selection::Box(b)));
        assert!(!remove_selection(&mut m, Selection::Hold));
        assert_eq!(Selection::of_shape(SolidId::NoFly(0)), Some(Selection::NoFly(0)));
        assert_eq!(Selection::of_shape(SolidId::Terrain), None);
        assert_eq!(Selection::of_shape(SolidId::Box(2)), Some(Selection::Box(2)));
        // A zone moves whole, by where its corners' mean goes.
        let z = add_no_fly(&mut m);
        let before = m.no_fly[z].polygon_xy_m.clone().unwrap();
        let at = selection_position(&m, Selection::NoFly(z)).unwrap();
        move_selection(&mut m, Selection::NoFly(z), at + DVec3::new(2.0, -1.0, 5.0));
        let after = m.no_fly[z].polygon_xy_m.clone().unwrap();
        for (p, q) in before.iter().zip(&after) {
            assert!((*q - *p - DVec2::new(2.0, -1.0)).length() < 1e-12, "{p} -> {q}");
        }
        // Over map 1's hold, it is refused by name until moved or undone.
        let refused = m.validate(0.3).unwrap_err().to_string();
        assert!(
            refused.contains("mission.hold_m") && refused.contains("no-fly 0"),
            "{refused}"
        );
        assert!(remove_selection(&mut m, Selection::NoFly(z)) && m.no_fly.is_empty());
    }

    #[test]
    fn moves_stay_inside_bounds() {
        let mut m = map();
        move_selection(&mut m, Selection::Hold, DVec3::splat(1e9));
        assert_eq!(m.mission.hold_m, m.bounds.max_m);
    }
}
