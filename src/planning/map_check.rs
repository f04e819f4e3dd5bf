//! A map's validation: every field checked, the first problem returned
//! with its field's name (`obstacles[2].radius_m`, `mission.hold_m`, ...).

use glam::DVec3;

use super::map::{MAX_EXTENT_M, MAX_OBSTACLES, Map, WAYPOINT_MARGIN_M};
use crate::error::{Error, Result, check_coord3, check_finite3};

impl Map {
    /// A terrain must be loaded where the map states one, and cover the
    /// bounds' x and y.
    fn check_terrain(&self) -> Result<()> {
        let (Some(_), ground) = (&self.terrain, &self.ground) else {
            return if self.ground.is_some() {
                Err(Error::invalid(
                    "terrain",
                    "a ground is loaded but the map states no [terrain]",
                ))
            } else {
                Ok(())
            };
        };
        let Some(ground) = ground else {
            return Err(Error::invalid(
                "terrain",
                "its heights were not read (parse the map with Map::parse_in)",
            ));
        };
        let (lo, hi) = ground.footprint_m();
        let b = &self.bounds;
        if lo.x > b.min_m.x || lo.y > b.min_m.y || hi.x < b.max_m.x || hi.y < b.max_m.y {
            return Err(Error::invalid(
                "terrain",
                format!(
                    "covers x {:.1} .. {:.1} m, y {:.1} .. {:.1} m: it must cover the bounds' x {} .. {} m, y {} .. {} m",
                    lo.x, hi.x, lo.y, hi.y, b.min_m.x, b.max_m.x, b.min_m.y, b.max_m.y
                ),
            ));
        }
        Ok(())
    }

    /// Checks every field; the first problem is returned with its field name.
    pub fn validate(&self, uav_radius_m: f64) -> Result<()> {
        if let Some(w) = &self.wind {
            w.validate()?;
        }
        if let Some(g) = &self.geo {
            g.validate("geo")?;
        }
        if let Some(b) = &self.benchmark {
            b.validate()?;
        }
        if self.moving_obstacles.len() > super::moving::MAX_MOVING {
            return Err(Error::invalid(
                "moving_obstacles",
                format!(
                    "{} moving obstacles, at most {} are supported",
                    self.moving_obstacles.len(),
                    super::moving::MAX_MOVING
                ),
            ));
        }
        for (i, o) in self.moving_obstacles.iter().enumerate() {
            o.validate(&format!("moving_obstacles[{i}]"))?;
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(Error::invalid(
                "obstacles",
                format!(
                    "{} obstacles, at most {MAX_OBSTACLES} are supported",
                    self.obstacles.len()
                ),
            ));
        }
        let b = &self.bounds;
        check_finite3("bounds.min_m", b.min_m.to_array())?;
        check_finite3("bounds.max_m", b.max_m.to_array())?;
        if !b.min_m.cmplt(b.max_m).all() {
            return Err(Error::invalid(
                "bounds",
                format!("min_m {:?} must be below max_m {:?} on every axis", b.min_m, b.max_m),
            ));
        }
        if (b.max_m - b.min_m).max_element() > MAX_EXTENT_M {
            return Err(Error::invalid(
                "bounds",
                format!(
                    "the box {:?} .. {:?} is larger than {MAX_EXTENT_M} m on a side",
                    b.min_m, b.max_m
                ),
            ));
        }
        for (field, n) in [
            ("cylinders", self.cylinders.len()),
            ("boxes", self.boxes.len()),
            ("no_fly", self.no_fly.len()),
        ] {
            if n > MAX_OBSTACLES {
                return Err(Error::invalid(
                    field,
                    format!("{n} {field}, at most {MAX_OBSTACLES} are supported"),
                ));
            }
        }
        for (i, c) in self.cylinders.iter().enumerate() {
            c.validate(&format!("cylinders[{i}]"), self.cylinder_ground_m(c))?;
            let bottom_m = self.cylinder_bottom_m(c);
            if c.top_m.is_none() && bottom_m >= self.bounds.max_m.z {
                return Err(Error::invalid(
                    format!("cylinders[{i}].bottom_m"),
                    format!(
                        "a cylinder with no top must start below the top of the bounds ({} m), got {} m",
                        self.bounds.max_m.z, bottom_m
                    ),
                ));
            }
        }
        for (i, b) in self.boxes.iter().enumerate() {
            b.validate(&format!("boxes[{i}]"))?;
        }
        self.check_terrain()?;
        for (i, z) in self.no_fly.iter().enumerate() {
            z.validate(&format!("no_fly[{i}]"), self.geo.as_ref())?;
            if z.ceiling_m.is_none() && z.floor_m >= self.bounds.max_m.z {
                return Err(Error::invalid(
                    format!("no_fly[{i}].floor_m"),
                    format!(
                        "a zone with no ceiling must start below the top of the bounds ({} m), got {} m",
                        self.bounds.max_m.z, z.floor_m
                    ),
                ));
            }
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_coord3(&format!("obstacles[{i}].center_m"), o.center_m.to_array())?;
            if !(o.radius_m.is_finite() && o.radius_m > 0.0) {
                return Err(Error::invalid(
                    format!("obstacles[{i}].radius_m"),
                    format!("obstacle {i} radius must be a finite number > 0, got {}", o.radius_m),
                ));
            }
        }
        let m = &self.mission;
        for (field, p) in [
            ("mission.start_m", m.start_m),
            ("mission.hold_m", m.hold_m),
            ("mission.release_m", m.release_m),
        ] {
            check_finite3(field, p.to_array())?;
            if self.ground.is_none() && p.z < 0.0 {
                return Err(Error::invalid(
                    field,
                    format!("{p:?} lies below the ground (z = 0); the world frame is Z up"),
                ));
            }
            let ground_m = self.ground_height_m(p.truncate());
            if p.z < ground_m {
                return Err(Error::invalid(
                    field,
                    format!("{p:?} lies below the terrain, whose ground there is at z = {ground_m:.3} m"),
                ));
            }
            if !b.contains(p) {
                return Err(Error::invalid(
                    field,
                    format!("{p:?} lies outside the bounds {:?} .. {:?}", b.min_m, b.max_m),
                ));
            }
            if let Some((i, o)) = self
                .obstacles
                .iter()
                .enumerate()
                .find(|(_, o)| p.distance(o.center_m) < o.radius_m + uav_radius_m)
            {
                return Err(Error::invalid(
                    field,
                    format!(
                        "{p:?} is inside obstacle {i} (centre {:?}, radius {} m) inflated by the UAV radius {uav_radius_m:.3} m",
                        o.center_m, o.radius_m
                    ),
                ));
            }
            let solids = self.shaped_solids();
            if let Some(s) = solids.iter().find(|s| s.signed_distance_to_point_m(p) < uav_radius_m) {
                return Err(Error::invalid(
                    field,
                    format!(
                        "{p:?} is inside {} inflated by the UAV radius {uav_radius_m:.3} m",
                        s.id
                    ),
                ));
            }
        }
        if let Some(b) = &self.best_known {
            check_finite_fields(
                "best_known",
                &[
                    ("length_m", b.length_m),
                    ("cost", b.cost),
                    ("min_clearance_m", b.min_clearance_m),
                    ("safety_margin_m", b.safety_margin_m),
                    ("uav_radius_m", b.uav_radius_m),
                ],
            )?;
            self.check_waypoint_list("best_known.waypoints_m", &b.waypoints_m)?;
        }
        if m.start_m.distance(m.hold_m) < 1e-6
            || m.hold_m.distance(m.release_m) < 1e-6
            || m.start_m.distance(m.release_m) < 1e-6
        {
            return Err(Error::invalid(
                "mission",
                "start, hold and release must be distinct points",
            ));
        }
        for (i, p) in self.paper.iter().enumerate() {
            check_finite_fields(
                &format!("paper[{i}]"),
                &[
                    ("path_length_m", p.path_length_m),
                    ("total_path_m", p.total_path_m),
                    ("rmse_m", p.rmse_m),
                    ("mission_time_s", p.mission_time_s),
                    ("energy_efficiency_pct", p.energy_efficiency_pct),
                ],
            )?;
            self.check_waypoint_list(&format!("paper[{i}].waypoints_m"), &p.waypoints_m)?;
        }
        Ok(())
    }

    /// Nine finite waypoints within the bounds grown by [`WAYPOINT_MARGIN_M`].
    fn check_waypoint_list(&self, field: &str, waypoints_m: &[DVec3]) -> Result<()> {
        if waypoints_m.len() != 9 {
            return Err(Error::invalid(
                field,
                format!("need 9 waypoints, got {}", waypoints_m.len()),
            ));
        }
        for (i, w) in waypoints_m.iter().enumerate() {
            self.check_waypoint(&format!("{field}[{i}]"), *w)?;
        }
        Ok(())
    }

    /// A flown waypoint: finite, and inside the bounds grown by
    /// [`WAYPOINT_MARGIN_M`] on every side.
    pub fn check_waypoint(&self, field: &str, w: DVec3) -> Result<()> {
        check_finite3(field, w.to_array())?;
        let grow = DVec3::splat(WAYPOINT_MARGIN_M);
        let (lo, hi) = (self.bounds.min_m - grow, self.bounds.max_m + grow);
        if !(w.cmpge(lo).all() && w.cmple(hi).all()) {
            return Err(Error::invalid(
                field,
                format!("{w:?} lies outside the map's bounds grown by {WAYPOINT_MARGIN_M} m ({lo:?} .. {hi:?})"),
            ));
        }
        Ok(())
    }
}

/// Every named number of a table must be finite; the error names `table.field`.
fn check_finite_fields(table: &str, fields: &[(&str, f64)]) -> Result<()> {
    match fields.iter().find(|(_, v)| !v.is_finite()) {
        Some((field, v)) => Err(Error::invalid(
            format!("{table}.{field}"),
            format!("must be a finite number, got {v}"),
        )),
        None => Ok(()),
    }
}
