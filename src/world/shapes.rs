//! Cylinders (masts, poles, trees) and boxes (buildings) as a map file
//! states them, and their checks by field.

use glam::{DQuat, DVec2, DVec3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_coord3};

/// How far above the search box a cylinder with no top reaches (m): it is
/// a finite solid for parry, and nothing of a plan or flight goes that high.
pub const OPEN_TOP_ABOVE_M: f64 = 1000.0;

/// A vertical cylinder: a mast, a pole, a tree, or one of SPSO's threats.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Where its axis stands (m, world x and y).
    pub center_xy_m: DVec2,
    /// Radius (m).
    pub radius_m: f64,
    /// Height of its bottom (m, world z); left out, it stands on the
    /// ground: z = 0, or on a map with terrain the lowest ground under it
    /// (see [`Cylinder::bottom_or_m`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bottom_m: Option<f64>,
    /// Height of its top (m, world z); left out, it has none (it reaches
    /// [`OPEN_TOP_ABOVE_M`] above any map's box).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_m: Option<f64>,
}

/// A box: a building, turned about the vertical by its yaw.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Building {
    /// Centre (m, world).
    pub center_m: DVec3,
    /// Half its size along its own x, y and z (m).
    pub half_extents_m: DVec3,
    /// Turn about the vertical, counter-clockwise from world x (degrees).
    #[serde(default)]
    pub yaw_deg: f64,
}

impl Cylinder {
    /// Its top, or the open top's stand-in above `ceiling_m`.
    pub fn top_or_m(&self, ceiling_m: f64) -> f64 {
        self.top_m.unwrap_or(ceiling_m + OPEN_TOP_ABOVE_M)
    }

    /// Its bottom, or `ground_m` (the lowest ground under it) where the
    /// file leaves it out.
    pub fn bottom_or_m(&self, ground_m: f64) -> f64 {
        self.bottom_m.unwrap_or(ground_m)
    }

    /// Checks every field, naming it under `field` (`cylinders[2]`); a
    /// left-out bottom is checked as `ground_m`.
    pub fn validate(&self, field: &str, ground_m: f64) -> Result<()> {
        check_coord3(
            &format!("{field}.center_xy_m"),
            [self.center_xy_m.x, self.center_xy_m.y, 0.0],
        )?;
        positive(&format!("{field}.radius_m"), self.radius_m)?;
        let bottom_m = self.bottom_or_m(ground_m);
        check_coord3(&format!("{field}.bottom_m"), [0.0, 0.0, bottom_m])?;
        if let Some(top) = self.top_m {
            check_coord3(&format!("{field}.top_m"), [0.0, 0.0, top])?;
            if top <= bottom_m {
                let which = if self.bottom_m.is_some() {
                    "the bottom"
                } else {
                    "the ground under it"
                };
                return Err(Error::invalid(
                    format!("{field}.top_m"),
                    format!("the top {top} m must be above {which} ({bottom_m} m)"),
                ));
            }
        }
        Ok(())
    }
}

impl Building {
    /// Checks every field, naming it under `field` (`boxes[0]`).
    pub fn validate(&self, field: &str) -> Result<()> {
        check_coord3(&format!("{field}.center_m"), self.center_m.to_array())?;
        let h = self.half_extents_m;
        check_coord3(&format!("{field}.half_extents_m"), h.to_array())?;
        if !h.cmpgt(DVec3::ZERO).all() {
            return Err(Error::invalid(
                format!("{field}.half_extents_m"),
                format!("every half extent must be > 0, got {h:?}"),
            ));
        }
        if !(self.yaw_deg.is_finite() && self.yaw_deg.abs() <= 360.0) {
            return Err(Error::invalid(
                format!("{field}.yaw_deg"),
                format!("must be a finite angle within +-360 degrees, got {}", self.yaw_deg),
            ));
        }
        Ok(())
    }

    pub(super) fn rotation(&self) -> DQuat {
        DQuat::from_rotation_z(self.yaw_deg.to_radians())
    }

    /// Its eight corners (m, world): the bottom four counter-clockwise, then the top four.
    pub fn corners_m(&self) -> [DVec3; 8] {
        let (h, r) = (self.half_extents_m, self.rotation());
        let mut out = [DVec3::ZERO; 8];
        for (k, c) in out.iter_mut().enumerate() {
            let sx = if matches!(k % 4, 1 | 2) { 1.0 } else { -1.0 };
            let sy = if k % 4 >= 2 { 1.0 } else { -1.0 };
            let sz = if k >= 4 { 1.0 } else { -1.0 };
            *c = self.center_m + r * DVec3::new(sx * h.x, sy * h.y, sz * h.z);
        }
        out
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be a finite number > 0, got {v}")))
    }
}
