//! The MAVLink numbers a mission uses: commands (MAV_CMD), frames
//! (MAV_FRAME) and the gripper's and winch's actions.

/// MAVLink commands used (MAV_CMD).
pub mod cmd {
    /// MAV_CMD_NAV_WAYPOINT.
    pub const NAV_WAYPOINT: u16 = 16;
    /// MAV_CMD_NAV_LOITER_TIME.
    pub const NAV_LOITER_TIME: u16 = 19;
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH.
    pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
    /// MAV_CMD_NAV_LAND.
    pub const NAV_LAND: u16 = 21;
    /// MAV_CMD_NAV_TAKEOFF.
    pub const NAV_TAKEOFF: u16 = 22;
    /// MAV_CMD_NAV_DELAY.
    pub const NAV_DELAY: u16 = 93;
    /// MAV_CMD_DO_CHANGE_SPEED.
    pub const DO_CHANGE_SPEED: u16 = 178;
    /// MAV_CMD_DO_GRIPPER.
    pub const DO_GRIPPER: u16 = 211;
    /// MAV_CMD_DO_WINCH.
    pub const DO_WINCH: u16 = 42600;
}

/// MAVLink frames used (MAV_FRAME).
pub mod frame {
    /// MAV_FRAME_GLOBAL: altitude above mean sea level (the home line of a waypoint file).
    pub const GLOBAL: u8 = 0;
    /// MAV_FRAME_MISSION: the item has no position.
    pub const MISSION: u8 = 2;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above home.
    pub const GLOBAL_RELATIVE_ALT: u8 = 3;
}

/// GRIPPER_ACTION_RELEASE.
pub const GRIPPER_RELEASE: f64 = 0.0;
/// GRIPPER_ACTION_GRAB.
pub const GRIPPER_GRAB: f64 = 1.0;
/// WINCH_RELATIVE_LENGTH_CONTROL.
pub const WINCH_RELATIVE_LENGTH: f64 = 1.0;
