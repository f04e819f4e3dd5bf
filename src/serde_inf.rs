//! JSON has no infinity: a clearance of +inf (a map without obstacles) is
//! written as `null` by serde_json and could not be read back. Fields that
//! may be infinite use `#[serde(with = "crate::serde_inf")]`: a non-finite
//! value is written as `null`, and `null` reads back as +inf.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes a finite value as a number, anything else as `null`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// Reads a number, or `null` as +inf.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct T {
        #[serde(with = "super")]
        v: f64,
    }

    #[test]
    fn infinity_round_trips_through_null() {
        let text = serde_json::to_string(&T { v: f64::INFINITY }).unwrap();
        assert_eq!(text, r#"{"v":null}"#);
        assert_eq!(serde_json::from_str::<T>(&text).unwrap(), T { v: f64::INFINITY });
        let finite = serde_json::to_string(&T { v: 0.25 }).unwrap();
        assert_eq!(serde_json::from_str::<T>(&finite).unwrap(), T { v: 0.25 });
    }
}
