//! Units of the mapping file: each quantity is given either by name (`"mm"`,
//! `"lbf"`, ...) or by a number, the factor that converts one unit of the CSV
//! into the SI unit (`force = 4.44822` is the same as `force = "lbf"`).

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;
use std::marker::PhantomData;

/// A physical quantity with named units and their factors to SI.
pub trait Quantity {
    /// The SI unit's name, e.g. `m`.
    const SI: &'static str;
    /// Accepted unit names and their factor to [`Quantity::SI`].
    const NAMES: &'static [(&'static str, f64)];
}

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $si:expr, [$(($u:expr, $f:expr)),* $(,)?]) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $name;
        impl Quantity for $name {
            const SI: &'static str = $si;
            const NAMES: &'static [(&'static str, f64)] = &[$(($u, $f)),*];
        }
    };
}

quantity!(
    /// Time: `s`, `ms`, `us`.
    Time, "s", [("s", 1.0), ("ms", 1e-3), ("us", 1e-6)]);
quantity!(
    /// Force: `N`, `kN`, `kgf` (9.80665 N), `lbf` (4.448222 N).
    Force, "N", [("N", 1.0), ("kN", 1e3), ("kgf", 9.80665), ("lbf", 4.448_221_615_260_5)]);
quantity!(
    /// Length: `m`, `cm`, `mm`.
    Length, "m", [("m", 1.0), ("cm", 1e-2), ("mm", 1e-3)]);
quantity!(
    /// Velocity: `m/s`, `mm/s`.
    Velocity, "m/s", [("m/s", 1.0), ("cm/s", 1e-2), ("mm/s", 1e-3)]);
quantity!(
    /// Acceleration: `m/s^2`, `g` (9.80665 m/s²).
    Accel, "m/s^2", [("m/s^2", 1.0), ("m/s2", 1.0), ("g", 9.80665)]);
quantity!(
    /// Angular velocity: `rad/s`, `deg/s`.
    AngVel, "rad/s", [("rad/s", 1.0), ("deg/s", std::f64::consts::PI / 180.0)]);

/// A unit of quantity `Q`: its factor to SI (and the name it was given by,
/// for messages and re-serialisation).
#[derive(Debug, Clone, PartialEq)]
pub struct Unit<Q> {
    factor: f64,
    name: Option<&'static str>,
    _q: PhantomData<Q>,
}

impl<Q: Quantity> Unit<Q> {
    /// The SI unit (factor 1).
    #[must_use]
    pub fn si() -> Self {
        Self::named(Q::SI).expect("SI unit is in the table")
    }

    /// The unit called `name`, if `Q` knows it.
    #[must_use]
    pub fn named(name: &str) -> Option<Self> {
        Q::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(n, f)| Self {
                factor: f,
                name: Some(n),
                _q: PhantomData,
            })
    }

    /// A unit given by its factor to SI; `None` unless finite and positive.
    #[must_use]
    pub fn from_factor(factor: f64) -> Option<Self> {
        (factor.is_finite() && factor > 0.0).then_some(Self {
            factor,
            name: None,
            _q: PhantomData,
        })
    }

    /// The factor converting a value in this unit to SI.
    #[must_use]
    pub fn factor(&self) -> f64 {
        self.factor
    }
}

impl<Q: Quantity> Default for Unit<Q> {
    fn default() -> Self {
        Self::si()
    }
}

impl<Q: Quantity> Serialize for Unit<Q> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.name {
            Some(n) => s.serialize_str(n),
            None => s.serialize_f64(self.factor),
        }
    }
}

struct UnitVisitor<Q>(PhantomData<Q>);

impl<Q: Quantity> UnitVisitor<Q> {
    fn expected() -> String {
        let names: Vec<String> = Q::NAMES.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        format!(
            "one of {} or a positive number (the factor to {})",
            names.join(", "),
            Q::SI
        )
    }
}

impl<'de, Q: Quantity> Visitor<'de> for UnitVisitor<Q> {
    type Value = Unit<Q>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&Self::expected())
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Unit::named(v)
            .ok_or_else(|| E::custom(format!("unknown unit `{v}`, expected {}", Self::expected())))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Unit::from_factor(v)
            .ok_or_else(|| E::custom(format!("unit factor {v} is not a positive number")))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        self.visit_f64(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.visit_f64(v as f64)
    }
}

impl<'de, Q: Quantity> Deserialize<'de> for Unit<Q> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UnitVisitor(PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct T {
        f: Unit<Force>,
    }

    #[test]
    fn names_and_factors_parse() {
        let t: T = toml::from_str("f = \"lbf\"").unwrap();
        assert!((t.f.factor() - 4.448_221_615_260_5).abs() < 1e-12);
        let t: T = toml::from_str("f = 2").unwrap();
        assert_eq!(t.f.factor(), 2.0);
        let e = toml::from_str::<T>("f = \"pound\"")
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("unknown unit `pound`") && e.contains("\"kgf\""),
            "{e}"
        );
        assert!(toml::from_str::<T>("f = -1.0").is_err());
    }
}
