//! Wind: a steady wind, Dryden turbulence and discrete "1 - cosine" gusts, as
//! a velocity of the air in the world frame (m/s). The airframe's drag acts on
//! the airspeed, v - w ([`super::Quadcopter::set_wind`]).
//!
//! **Dryden turbulence**, low-altitude form of MIL-F-8785C (section 3.7) and
//! MIL-HDBK-1797 (appendix A, 4.9.2), altitude h in feet (the standards' unit),
//! W20 the wind speed at 20 ft (6.1 m):
//! - scale lengths: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2;
//! - intensities: sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4;
//! - shaping filters, with V the speed at which the air passes the vehicle:
//!   H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u/V) s),
//!   H_v,w(s) = sigma sqrt(L / (pi V)) (1 + sqrt(3) (L/V) s) / (1 + (L/V) s)^2.
//!
//! The axes are the standards' low-altitude ones: u along the mean wind's
//! horizontal direction (x when there is none), v horizontal across it, w up.
//! The altitude is clamped to 10..1000 ft, the model's range. The standards
//! write V for an aircraft's airspeed; a quadcopter at a few m/s mostly sits
//! in air that the mean wind carries past it (Taylor's frozen turbulence), so
//! V = max(W20, 1 m/s) here: the turbulence's time scales are L / V.
//!
//! The filters are run at the simulation step from seeded unit white noise:
//! u is an exact first-order Gauss-Markov update (variance sigma_u^2 and
//! autocorrelation exp(-V tau / L_u) at any step); v and w are the second-order
//! Dryden form built from two first-order stages, scaled to variance sigma^2
//! (their autocorrelation is sigma^2 (1 - V tau / (2L)) exp(-V tau / L), whose
//! integral scale is L / 2). Same seed, same wind, on every machine.
//!
//! **Discrete gust** ("1 - cosine", MIL-F-8785C 3.7.4 in time instead of
//! distance): w(t) = A (1 - cos(2 pi (t - t0) / T)) / 2 for t0 <= t <= t0 + T,
//! so the peak A is reached at t0 + T / 2.

use glam::DVec3;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One foot (m).
const FT_M: f64 = 0.3048;
/// The low-altitude model's range (ft).
const MIN_ALTITUDE_FT: f64 = 10.0;
/// See [`MIN_ALTITUDE_FT`].
const MAX_ALTITUDE_FT: f64 = 1000.0;
/// Slowest convection speed of the turbulence (m/s).
const MIN_CONVECTION_M_S: f64 = 1.0;
/// Largest wind speed accepted anywhere (m/s): a hurricane is about 70.
pub const MAX_WIND_M_S: f64 = 100.0;

/// Dryden turbulence settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Turbulence {
    /// W20: the wind speed at 6.1 m (20 ft), m/s; sets the intensities and the time scales.
    pub wind_at_6m_m_s: f64,
}

/// A "1 - cosine" gust.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct Gust {
    /// Peak wind of the gust, world frame (m/s).
    pub peak_m_s: [f64; 3],
    /// When the gust starts (s, mission time).
    pub start_s: f64,
    /// How long it lasts (s); the peak is at `start_s + duration_s / 2`.
    pub duration_s: f64,
}

impl Gust {
    /// The gust's wind at time `t_s`.
    pub fn wind_at(&self, t_s: f64) -> DVec3 {
        let phase = (t_s - self.start_s) / self.duration_s;
        if !(0.0..=1.0).contains(&phase) {
            return DVec3::ZERO;
        }
        DVec3::from_array(self.peak_m_s) * (0.5 * (1.0 - (2.0 * std::f64::consts::PI * phase).cos()))
    }
}

/// The wind of a flight: the `[wind]` table of a map or a wind file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct WindConfig {
    /// Steady wind, world frame (m/s): the air's velocity (blowing toward +x for [3, 0, 0]).
    #[serde(default)]
    pub steady_m_s: [f64; 3],
    /// Dryden turbulence, if any.
    #[serde(default)]
    pub turbulence: Option<Turbulence>,
    /// Discrete gusts.
    #[serde(default)]
    pub gusts: Vec<Gust>,
}

/// The named presets.
pub const PRESETS: [&str; 4] = ["calm", "light", "moderate", "severe"];

impl WindConfig {
    /// No wind.
    pub fn calm() -> Self {
        Self::default()
    }

    /// A preset by name. `light`, `moderate` and `severe` are the low-altitude
    /// turbulence levels of MIL-HDBK-1797 (appendix A, figure 266; also
    /// MIL-F-8785C 3.7.3): W20 = 15, 30 and 45 knots (7.7, 15.4 and 23.1 m/s),
    /// with a steady wind of W20 along +x, since W20 is by definition the mean
    /// wind measured at 20 ft.
    pub fn preset(name: &str) -> Result<Self> {
        let knots = match name.to_ascii_lowercase().as_str() {
            "calm" => return Ok(Self::calm()),
            "light" => 15.0,
            "moderate" => 30.0,
            "severe" => 45.0,
            _ => {
                return Err(Error::invalid(
                    "wind",
                    format!(
                        "unknown wind preset {name:?}; use {} or a TOML file",
                        PRESETS.join(", ")
                    ),
                ));
            }
        };
        let w20 = knots * 0.514_444;
        Ok(Self {
            steady_m_s: [w20, 0.0, 0.0],
            turbulence: Some(Turbulence { wind_at_6m_m_s: w20 }),
            gusts: Vec::new(),
        })
    }

    /// Parses a wind file: the fields of [`WindConfig`] at the top level, or under `[wind]`.
    pub fn from_toml(text: &str) -> Result<Self> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| Error::invalid("wind", e.to_string()))?;
        let value = match table.remove("wind") {
            Some(inner) if table.is_empty() => inner,
            Some(_) => return Err(Error::invalid("wind", "a wind file holds [wind] and nothing else")),
            None => toml::Value::Table(table),
        };
        let parsed: WindConfig = value
            .try_into()
            .map_err(|e: toml::de::Error| Error::invalid("wind", e.to_string()))?;
        parsed.validate()?;
        Ok(parsed)
    }

    /// What `--wind` and the Python `wind=` take: a preset name
    /// ([`PRESETS`], any case) or the path of a wind file ([`Self::from_toml`]).
    pub fn from_preset_or_file(name_or_path: &str) -> Result<Self> {
        if PRESETS.iter().any(|p| p.eq_ignore_ascii_case(name_or_path)) {
            return Self::preset(name_or_path);
        }
        let path = std::path::Path::new(name_or_path);
        if !path.exists() {
            return Err(Error::invalid(
                "wind",
                format!(
                    "{name_or_path:?}: unknown wind preset and no such file; use {} or a TOML file",
                    PRESETS.join(", ")
                ),
            ));
        }
        let text = crate::fsio::read_text(path).map_err(|e| Error::Io {
            path: name_or_path.to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text).map_err(|e| e.in_file(path))
    }

    /// True when there is no wind at all.
    pub fn is_calm(&self) -> bool {
        self.steady_m_s == [0.0; 3] && self.turbulence.is_none() && self.gusts.is_empty()
    }

    /// Rejects non-finite or negative values and speeds past [`MAX_WIND_M_S`], naming the field.
    pub fn validate(&self) -> Result<()> {
        let speed_ok = |v: [f64; 3]| v.iter().all(|c| c.is_finite()) && DVec3::from_array(v).length() <= MAX_WIND_M_S;
        if !speed_ok(self.steady_m_s) {
            return Err(Error::invalid(
                "wind.steady_m_s",
                format!(
                    "need finite components and a speed <= {MAX_WIND_M_S} m/s, got {:?}",
                    self.steady_m_s
                ),
            ));
        }
        if let Some(t) = self.turbulence
            && !(t.wind_at_6m_m_s.is_finite() && (0.0..=MAX_WIND_M_S).contains(&t.wind_at_6m_m_s))
        {
            return Err(Error::invalid(
                "wind.turbulence.wind_at_6m_m_s",
                format!("need 0..={MAX_WIND_M_S} m/s, got {}", t.wind_at_6m_m_s),
            ));
        }
        for (i, g) in self.gusts.iter().enumerate() {
            if !speed_ok(g.peak_m_s) {
                return Err(Error::invalid(
                    format!("wind.gusts[{i}].peak_m_s"),
                    format!("need finite components and a speed <= {MAX_WIND_M_S} m/s"),
                ));
            }
            if !(g.start_s.is_finite() && g.start_s >= 0.0) {
                return Err(Error::invalid(
                    format!("wind.gusts[{i}].start_s"),
                    "need a finite time >= 0",
                ));
            }
            if !(g.duration_s.is_finite() && g.duration_s > 0.0) {
                return Err(Error::invalid(
                    format!("wind.gusts[{i}].duration_s"),
                    "need a finite duration > 0",
                ));
            }
        }
        Ok(())
    }
}

/// Dryden scale lengths and intensities at an altitude (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenScales {
    /// L_u = L_v (m).
    pub horizontal_length_m: f64,
    /// L_w (m).
    pub vertical_length_m: f64,
    /// sigma_u = sigma_v (m/s).
    pub horizontal_sigma_m_s: f64,
    /// sigma_w (m/s).
    pub vertical_sigma_m_s: f64,
}

impl DrydenScales {
    /// The low-altitude formulas at `altitude_m` (clamped to 10..1000 ft) for W20 = `w20_m_s`.
    pub fn at(altitude_m: f64, w20_m_s: f64) -> Self {
        let h_ft = (altitude_m / FT_M).clamp(MIN_ALTITUDE_FT, MAX_ALTITUDE_FT);
        let f = 0.177 + 0.000_823 * h_ft;
        let sigma_w = 0.1 * w20_m_s;
        Self {
            horizontal_length_m: h_ft / f.powf(1.2) * FT_M,
            vertical_length_m: h_ft * FT_M,
            horizontal_sigma_m_s: sigma_w / f.powf(0.4),
            vertical_sigma_m_s: sigma_w,
        }
    }
}

/// The turbulence filters' state.
#[derive(Clone, Debug)]
struct DrydenState {
    w20_m_s: f64,
    convection_m_s: f64,
    /// Unit-variance first-order stage of u, v, w.
    first: DVec3,
    /// Second stage of v and w (x unused).
    second: DVec3,
}

/// The wind along a flight, stepped with the simulation.
#[derive(Clone, Debug)]
pub struct WindField {
    config: WindConfig,
    dryden: Option<DrydenState>,
    /// Unit vectors of the turbulence's u and v axes (w is z).
    u_axis: DVec3,
    v_axis: DVec3,
    rng: Xoshiro256PlusPlus,
}

impl WindField {
    /// The wind of `config`, its turbulence drawn from `seed`.
    pub fn new(config: &WindConfig, seed: u64) -> Self {
        let horizontal = DVec3::new(config.steady_m_s[0], config.steady_m_s[1], 0.0);
        let u_axis = horizontal.try_normalize().unwrap_or(DVec3::X);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let dryden = config.turbulence.map(|t| {
            // Start in the filters' stationary distribution, not at rest.
            let mut draw = || -> f64 { StandardNormal.sample(&mut rng) };
            let first = DVec3::new(draw(), draw(), draw());
            // The second stage given the first: its stationary correlation with the first is 1/2 and its variance 1/2.
            let extra = DVec3::new(0.0, draw(), draw()) * 0.5;
            DrydenState {
                w20_m_s: t.wind_at_6m_m_s,
                convection_m_s: t.wind_at_6m_m_s.max(MIN_CONVECTION_M_S),
                first,
                second: first * 0.5 + extra,
            }
        });
        Self {
            config: config.clone(),
            dryden,
            u_axis,
            v_axis: DVec3::Z.cross(u_axis),
            rng,
        }
    }

    /// The steady part plus the gusts at `t_s` (no turbulence).
    pub fn deterministic_at(&self, t_s: f64) -> DVec3 {
        self.config
            .gusts
            .iter()
            .fold(DVec3::from_array(self.config.steady_m_s), |w, g| w + g.wind_at(t_s))
    }

    /// The wind now, at `t_s` and `altitude_m`, then advances the turbulence by `dt_s`.
    pub fn sample_and_step(&mut self, t_s: f64, altitude_m: f64, dt_s: f64) -> DVec3 {
        let base = self.deterministic_at(t_s);
        let Some(d) = self.dryden.as_mut() else {
            return base;
        };
        let s = DrydenScales::at(altitude_m, d.w20_m_s);
        let sqrt3 = 3f64.sqrt();
        // Second-order Dryden output from the two stages, variance sigma^2.
        let lateral =
            |first: f64, second: f64| (sqrt3 * first + (1.0 - sqrt3) * second) * std::f64::consts::FRAC_1_SQRT_2;
        let u = s.horizontal_sigma_m_s * d.first.x;
        let v = s.horizontal_sigma_m_s * lateral(d.first.y, d.second.y);
        let w = s.vertical_sigma_m_s * lateral(d.first.z, d.second.z);
        let turbulence = self.u_axis * u + self.v_axis * v + DVec3::Z * w;
        // Advance: exact Gauss-Markov update of each first stage, and the
        // second stage as the first-order filter of the first.
        let a_h = (-dt_s * d.convection_m_s / s.horizontal_length_m).exp();
        let a_v = (-dt_s * d.convection_m_s / s.vertical_length_m).exp();
        let a = DVec3::new(a_h, a_h, a_v);
        let mut draw = || -> f64 { StandardNormal.sample(&mut self.rng) };
        let noise = DVec3::new(draw(), draw(), draw());
        let first = d.first;
        d.second = a * d.second + (DVec3::ONE - a) * first;
        d.first = a * first + (DVec3::ONE - a * a).max(DVec3::ZERO).powf(0.5) * noise;
        base + turbulence
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_follow_the_standard_at_100_ft() {
        // h = 100 ft: f = 0.2593, L_u = 100 / f^1.2 = 505 ft, sigma_u / sigma_w = f^-0.4 = 1.716.
        let s = DrydenScales::at(100.0 * FT_M, 10.0);
        assert!(
            (s.horizontal_length_m / FT_M - 505.3).abs() < 0.5,
            "{}",
            s.horizontal_length_m / FT_M
        );
        assert!((s.vertical_length_m / FT_M - 100.0).abs() < 1e-9);
        assert!((s.vertical_sigma_m_s - 1.0).abs() < 1e-12);
        assert!(
            (s.horizontal_sigma_m_s - 1.716).abs() < 1e-3,
            "{}",
            s.horizontal_sigma_m_s
        );
        // Below 10 ft the model holds at 10 ft.
        assert_eq!(DrydenScales::at(0.5, 10.0), DrydenScales::at(10.0 * FT_M, 10.0));
    }

    #[test]
    fn presets_and_bad_values_are_named() {
        assert!(WindConfig::preset("calm").unwrap().is_calm());
        let m = WindConfig::preset("Moderate").unwrap();
        assert!((m.steady_m_s[0] - 15.43).abs() < 0.01);
        assert!(
            WindConfig::preset("gale")
                .unwrap_err()
                .to_string()
                .contains("unknown wind preset")
        );
        let bad = WindConfig::from_toml("[wind]\nturbulence = { wind_at_6m_m_s = -1.0 }\n").unwrap_err();
        assert!(bad.to_string().contains("wind.turbulence.wind_at_6m_m_s"), "{bad}");
        let bad = WindConfig::from_toml("steady_m_s = [nan, 0.0, 0.0]\n").unwrap_err();
        assert!(bad.to_string().contains("wind.steady_m_s"), "{bad}");
        let bad = WindConfig::from_toml("[[gusts]]\npeak_m_s = [1.0, 0.0, 0.0]\nstart_s = 1.0\nduration_s = 0.0\n")
            .unwrap_err();
        assert!(bad.to_string().contains("wind.gusts[0].duration_s"), "{bad}");
        let bad = WindConfig::from_toml("[wind]\nsteady = [1.0, 0.0, 0.0]\n").unwrap_err();
        assert!(bad.to_string().contains("steady"), "{bad}");
    }
}
