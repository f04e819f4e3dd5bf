//! Whether a mission's straight lines stay above the ground: the flat
//! ground (z = 0) or a map's terrain.

use glam::DVec3;

use super::mission::Options;
use crate::planning::Map;

/// Whether the lines through `corners` stay above the ground: on a flat
/// ground their corners do; over a terrain every line keeps the UAV radius
/// and the margin above it, or as much as the lower of its ends has (a line
/// down to a stop on the ground), exactly (`Terrain::depth_below_along_m`).
pub(super) fn above_ground(corners: &[DVec3], map: &Map, o: &Options) -> bool {
    let Some(t) = &map.ground else {
        return corners.iter().all(|p| p.z >= -1e-9);
    };
    if corners.iter().any(|p| t.height_above_m(*p) < -1e-9) {
        return false;
    }
    corners.windows(2).all(|w| {
        let floor_m = t
            .height_above_m(w[0])
            .min(t.height_above_m(w[1]))
            .min(o.uav_radius_m + o.margin_m);
        t.depth_below_along_m(w[0], w[1], floor_m) <= 1e-9
    })
}
