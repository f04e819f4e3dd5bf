//! Rigid-body dynamics of the quadcopter (Eq. 1-4) and its fixed-step RK4 integrator.
//!
//! Frames: the world frame is **Z up** (x east, y north, z up, metres), the body
//! frame is x forward, y left, z up. The paper prints Eq. 3 for z down (gravity
//! +g, thrust -u_1); converted once here, it reads
//!   m a_world = R_world_from_body (0, 0, u_1) - K_d (v_world - w_world) - m g z_world,
//! with w the wind (zero in still air, see [`super::wind`]).
//! Attitude is a unit quaternion (no gimbal lock); Euler angles (Z-Y-X: yaw,
//! pitch, roll, Eq. 1) are derived for control and telemetry. Rotational
//! dynamics are Euler's equations in the body frame with the rotor
//! gyroscopic term: J w_dot = tau - w x (J w) - w x h_rotors.
//! Motor speeds follow their commands through a first-order lag and stay in
//! [0, w_max].

use glam::{DQuat, DVec3};

use super::params::{GRAVITY_M_S2, MassProperties, VehicleParams};
use super::power::PowerModel;
use super::rotors::{RotorCoefficients, Wrench, net_rotor_speed_rad_s};

/// Full simulated state of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState {
    /// Position of the centre of mass in the world frame (m).
    pub pos_world_m: DVec3,
    /// Velocity in the world frame (m/s).
    pub vel_world_m_s: DVec3,
    /// Attitude: rotates body vectors into the world frame.
    pub world_from_body: DQuat,
    /// Body angular rates p, q, r (rad/s).
    pub rates_body_rad_s: DVec3,
    /// Actual motor speeds (rad/s).
    pub motor_rad_s: [f64; 4],
}

impl VehicleState {
    /// At rest at `pos_world_m`, level, motors spinning at `motor_rad_s`.
    pub fn at_rest(pos_world_m: DVec3, motor_rad_s: f64) -> Self {
        Self {
            pos_world_m,
            vel_world_m_s: DVec3::ZERO,
            world_from_body: DQuat::IDENTITY,
            rates_body_rad_s: DVec3::ZERO,
            motor_rad_s: [motor_rad_s; 4],
        }
    }

    /// True when every component is a finite number.
    pub fn is_finite(&self) -> bool {
        self.pos_world_m.is_finite()
            && self.vel_world_m_s.is_finite()
            && self.world_from_body.is_finite()
            && self.rates_body_rad_s.is_finite()
            && self.motor_rad_s.iter().all(|w| w.is_finite())
    }

    /// Euler angles (roll, pitch, yaw) in radians, Z-Y-X convention (Eq. 1).
    pub fn euler_rad(&self) -> DVec3 {
        euler_zyx_rad(self.world_from_body)
    }
}

/// Roll, pitch, yaw (rad) of a unit quaternion, Z-Y-X convention (Eq. 1).
/// Written out: glam's generic conversion goes through a matrix and is several
/// times slower, and the 250 Hz attitude sensor calls this.
pub fn euler_zyx_rad(q: DQuat) -> DVec3 {
    let roll = (2.0 * (q.w * q.x + q.y * q.z)).atan2(1.0 - 2.0 * (q.x * q.x + q.y * q.y));
    let pitch = (2.0 * (q.w * q.y - q.z * q.x)).clamp(-1.0, 1.0).asin();
    let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
    DVec3::new(roll, pitch, yaw)
}

/// The attitude quaternion of roll, pitch, yaw (rad), Z-Y-X convention (Eq. 1):
/// q = q_z(yaw) q_y(pitch) q_x(roll). The same formula, term for term, as
/// glam's `DQuat::from_euler(EulerRot::ZYX, yaw, pitch, roll)`, without its
/// run-time dispatch on the rotation order (the 250 Hz estimator calls this).
#[inline]
pub fn quat_from_euler_zyx(euler_rad: DVec3) -> DQuat {
    let (sr, cr) = (euler_rad.x * 0.5).sin_cos();
    let (sp, cp) = (euler_rad.y * 0.5).sin_cos();
    let (sy, cy) = (euler_rad.z * 0.5).sin_cos();
    let (cc, cs, sc, ss) = (cr * cy, cr * sy, sr * cy, sr * sy);
    DQuat::from_xyzw(
        cp * sc - sp * cs,
        cp * ss + sp * cc,
        cp * cs - sp * sc,
        cp * cc + sp * ss,
    )
}

/// Time derivative of [`VehicleState`].
#[derive(Clone, Copy, Debug)]
struct StateRate {
    vel: DVec3,
    acc: DVec3,
    quat_dot: DQuat,
    rates_dot: DVec3,
    motor_dot: [f64; 4],
}

/// The plant: parameters, current mass properties and the integrator step.
#[derive(Clone, Debug)]
pub struct Quadcopter {
    params: VehicleParams,
    mass: MassProperties,
    power: PowerModel,
    /// The constants the derivative reads, evaluated 4000 times per simulated second.
    k: RateConstants,
    /// The air's velocity (world frame, m/s), held over a step: drag acts on v - w.
    wind_world_m_s: DVec3,
}

/// What [`Quadcopter::rate`] derives from the parameters and the current mass,
/// formed once so the 1 kHz step neither divides nor recombines parameters.
/// Products are formed in the order Eq. 6 evaluates them, so the results are
/// the same, bit for bit, as computing them inline.
#[derive(Clone, Copy, Debug)]
struct RateConstants {
    rotors: RotorCoefficients,
    drag_n_s_per_m: DVec3,
    inv_motor_tau_per_s: f64,
    inv_mass_per_kg: f64,
    inv_inertia: DVec3,
}

impl Quadcopter {
    /// A vehicle without payload.
    pub fn new(params: VehicleParams) -> Self {
        let mass = params.mass_properties(false);
        let k = RateConstants {
            rotors: RotorCoefficients::new(&params),
            drag_n_s_per_m: DVec3::from_array(params.drag.linear_n_s_per_m),
            inv_motor_tau_per_s: 1.0 / params.rotor.motor_time_constant_s,
            inv_mass_per_kg: 1.0 / mass.mass_kg,
            inv_inertia: mass.inertia_kg_m2.recip(),
        };
        Self {
            power: PowerModel::new(&params),
            mass,
            k,
            wind_world_m_s: DVec3::ZERO,
            params,
        }
    }

    /// The airframe constants.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// Current true mass and inertia.
    pub fn mass_properties(&self) -> MassProperties {
        self.mass
    }

    /// Picks up (true) or drops (false) the payload: mass and inertia step (Eq. 5).
    pub fn set_payload(&mut self, held: bool) {
        self.mass = self.params.mass_properties(held);
        self.k.inv_mass_per_kg = 1.0 / self.mass.mass_kg;
        self.k.inv_inertia = self.mass.inertia_kg_m2.recip();
    }

    /// Sets the air's velocity (world frame, m/s) for the next steps: the
    /// translational drag of Eq. 3 acts on the airspeed v - w. Zero wind gives
    /// bit for bit the still-air flight.
    pub fn set_wind(&mut self, wind_world_m_s: DVec3) {
        self.wind_world_m_s = wind_world_m_s;
    }

    /// The air's velocity now (world frame, m/s).
    pub fn wind_world_m_s(&self) -> DVec3 {
        self.wind_world_m_s
    }

    /// Total electrical power at the given motor speeds (Eq. 21), W.
    pub fn power_w(&self, motor_rad_s: &[f64; 4]) -> f64 {
        self.power.motors_w(motor_rad_s)
    }

    /// What an ideal accelerometer reads: non-gravitational acceleration
    /// (thrust and drag over mass) in the body frame (m/s^2).
    pub fn specific_force_body_m_s2(&self, s: &VehicleState) -> DVec3 {
        let wrench = self.k.rotors.wrench_from_squared(&s.motor_rad_s.map(|w| w * w));
        let drag_world = self.k.drag_n_s_per_m * (s.vel_world_m_s - self.wind_world_m_s);
        let drag_body = s.world_from_body.inverse() * drag_world;
        (DVec3::new(0.0, 0.0, wrench.thrust_n) - drag_body) * self.k.inv_mass_per_kg
    }

    /// The state derivative (Eq. 2-4 and the motor lag) at `s` with the motor
    /// commands `motor_cmd_rad_s`.
    #[inline(always)]
    fn rate(&self, s: &VehicleState, motor_cmd_rad_s: &[f64; 4]) -> StateRate {
        let k = &self.k;
        let Wrench {
            thrust_n,
            torque_body_nm,
        } = k.rotors.wrench_from_squared(&s.motor_rad_s.map(|w| w * w));
        // Body z axis in the world frame, the third column of the rotation matrix.
        let q = s.world_from_body;
        let z_body = DVec3::new(
            2.0 * (q.x * q.z + q.w * q.y),
            2.0 * (q.y * q.z - q.w * q.x),
            1.0 - 2.0 * (q.x * q.x + q.y * q.y),
        );
        let thrust_world = z_body * thrust_n;
        let drag = k.drag_n_s_per_m * (s.vel_world_m_s - self.wind_world_m_s);
        let acc = (thrust_world - drag) * k.inv_mass_per_kg - DVec3::new(0.0, 0.0, GRAVITY_M_S2);

        let w = s.rates_body_rad_s;
        let h_rotors = DVec3::new(
            0.0,
            0.0,
            -self.params.rotor.rotor_inertia_kg_m2 * net_rotor_speed_rad_s(&s.motor_rad_s),
        );
        let rates_dot = (torque_body_nm - w.cross(self.mass.inertia_kg_m2 * w + h_rotors)) * k.inv_inertia;
        // q_dot = q (0, w / 2): the quaternion product with a zero scalar part
        // written out (glam's general product multiplies by that zero).
        let (hx, hy, hz) = (0.5 * w.x, 0.5 * w.y, 0.5 * w.z);
        let quat_dot = DQuat::from_xyzw(
            q.w * hx + q.y * hz - q.z * hy,
            q.w * hy - q.x * hz + q.z * hx,
            q.w * hz + q.x * hy - q.y * hx,
            -(q.x * hx) - q.y * hy - q.z * hz,
        );

        let motor_dot = std::array::from_fn(|i| (motor_cmd_rad_s[i] - s.motor_rad_s[i]) * k.inv_motor_tau_per_s);
        StateRate {
            vel: s.vel_world_m_s,
            acc,
            quat_dot,
            rates_dot,
            motor_dot,
        }
    }

    /// Advances the state by `dt_s` with one classical Runge-Kutta 4 step, the
    /// motor commands held constant over the step (zero-order hold).
    pub fn step_rk4(&self, s: &VehicleState, motor_cmd_rad_s: &[f64; 4], dt_s: f64) -> VehicleState {
        let w_max = self.params.rotor.max_speed_rad_s;
        let cmd = motor_cmd_rad_s.map(|w| w.clamp(0.0, w_max));
        let k1 = self.rate(s, &cmd);
        let k2 = self.rate(&advance(s, &k1, 0.5 * dt_s), &cmd);
        let k3 = self.rate(&advance(s, &k2, 0.5 * dt_s), &cmd);
        let k4 = self.rate(&advance(s, &k3, dt_s), &cmd);
        let h6 = dt_s / 6.0;
        VehicleState {
            pos_world_m: s.pos_world_m + (k1.vel + 2.0 * (k2.vel + k3.vel) + k4.vel) * h6,
            vel_world_m_s: s.vel_world_m_s + (k1.acc + 2.0 * (k2.acc + k3.acc) + k4.acc) * h6,
            world_from_body: (s.world_from_body + (k1.quat_dot + (k2.quat_dot + k3.quat_dot) * 2.0 + k4.quat_dot) * h6)
                .normalize(),
            rates_body_rad_s: s.rates_body_rad_s
                + (k1.rates_dot + 2.0 * (k2.rates_dot + k3.rates_dot) + k4.rates_dot) * h6,
            motor_rad_s: std::array::from_fn(|i| {
                let d = k1.motor_dot[i] + 2.0 * (k2.motor_dot[i] + k3.motor_dot[i]) + k4.motor_dot[i];
                (s.motor_rad_s[i] + d * h6).clamp(0.0, w_max)
            }),
        }
    }
}

#[inline(always)]
fn advance(s: &VehicleState, d: &StateRate, h: f64) -> VehicleState {
    VehicleState {
        pos_world_m: s.pos_world_m + d.vel * h,
        vel_world_m_s: s.vel_world_m_s + d.acc * h,
        world_from_body: s.world_from_body + d.quat_dot * h,
        rates_body_rad_s: s.rates_body_rad_s + d.rates_dot * h,
        motor_rad_s: std::array::from_fn(|i| s.motor_rad_s[i] + d.motor_dot[i] * h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_matches_glam() {
        let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, -0.3, 0.2);
        let e = euler_zyx_rad(q);
        assert!((e - DVec3::new(0.2, -0.3, 0.7)).length() < 1e-12, "{e:?}");
    }

    #[test]
    fn quat_from_euler_is_glams_bit_for_bit() {
        for k in 0..200 {
            let t = f64::from(k);
            let e = DVec3::new((0.37 * t).sin() * 3.0, (0.11 * t).cos() * 1.5, (0.23 * t).sin() * 3.1);
            let ours = quat_from_euler_zyx(e);
            let glams = DQuat::from_euler(glam::EulerRot::ZYX, e.z, e.y, e.x);
            assert_eq!(ours.to_array(), glams.to_array(), "{e:?}");
            assert!((euler_zyx_rad(ours) - e).length() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn hover_speed_balances_gravity() {
        let quad = Quadcopter::new(VehicleParams::default());
        let w = quad.params().hover_speed_rad_s(quad.mass_properties().mass_kg);
        let mut s = VehicleState::at_rest(DVec3::new(0.0, 0.0, 10.0), w);
        for _ in 0..1000 {
            s = quad.step_rk4(&s, &[w; 4], 1e-3);
        }
        assert!((s.pos_world_m.z - 10.0).abs() < 1e-9, "{:?}", s.pos_world_m);
        assert!(s.rates_body_rad_s.length() < 1e-12);
    }

    #[test]
    fn free_fall_matches_gravity() {
        let quad = Quadcopter::new(VehicleParams::default());
        let mut s = VehicleState::at_rest(DVec3::ZERO, 0.0);
        for _ in 0..1000 {
            s = quad.step_rk4(&s, &[0.0; 4], 1e-3);
        }
        // With drag the fall is slightly shorter than g t^2 / 2.
        let z = -s.pos_world_m.z;
        assert!(z < 0.5 * GRAVITY_M_S2 && z > 0.48 * GRAVITY_M_S2, "{z}");
    }

    #[test]
    fn front_motor_faster_pitches_nose_up() {
        // tau_y = l K_T (w3^2 - w1^2): front (1) faster -> negative pitch rate (nose up in FLU).
        let quad = Quadcopter::new(VehicleParams::default());
        let w = 600.0;
        let s0 = VehicleState::at_rest(DVec3::ZERO, w);
        let mut s = s0;
        s.motor_rad_s = [w + 20.0, w, w - 20.0, w];
        let s1 = quad.step_rk4(&s, &s.motor_rad_s, 1e-3);
        assert!(s1.rates_body_rad_s.y < 0.0);
        assert!(s1.rates_body_rad_s.x.abs() < 1e-6 * s1.rates_body_rad_s.y.abs());
    }
}
