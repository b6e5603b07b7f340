//! Distributions of study parameters, as written in a study file.
//!
//! A distribution is either a bare number (a constant) or an inline table
//! with exactly one of
//!
//! - `value = x` — a constant,
//! - `normal = [mean, sd]`,
//! - `lognormal = [mean, sd]` — mean and standard deviation **of the value
//!   itself** (not of its logarithm), so `{ lognormal = [0.25, 0.06] }` has
//!   mean 0.25,
//! - `uniform = [lo, hi]`,
//!
//! and optional bounds `min`, `max`: a draw outside them is redrawn (up to
//! 64 times, then clamped), i.e. a truncated distribution.
//!
//! Sampling uses `rand_distr`; only the parsing and the truncation are
//! written here.

use std::fmt;

use rand::Rng;
use rand_distr::{Distribution, LogNormal, Normal, Uniform};
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The shape of a [`Dist`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Always the same value.
    Constant(f64),
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        sd: f64,
    },
    /// Lognormal given by the mean and standard deviation of the value.
    LogNormal {
        /// Mean of the value (> 0).
        mean: f64,
        /// Standard deviation of the value (>= 0).
        sd: f64,
    },
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end (>= lo).
        hi: f64,
    },
}

/// A distribution of one numeric study parameter. See the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dist {
    /// The shape.
    pub shape: Shape,
    /// Lower bound (inclusive), if any.
    pub min: Option<f64>,
    /// Upper bound (inclusive), if any.
    pub max: Option<f64>,
}

impl Dist {
    /// A constant.
    #[must_use]
    pub fn constant(v: f64) -> Self {
        Dist {
            shape: Shape::Constant(v),
            min: None,
            max: None,
        }
    }

    /// Checks the parameters; the message says what was expected.
    pub fn check(&self) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} must be finite, found {v}"))
            }
        };
        match self.shape {
            Shape::Constant(v) => finite("value", v)?,
            Shape::Normal { mean, sd } => {
                finite("normal mean", mean)?;
                finite("normal sd", sd)?;
                if sd < 0.0 {
                    return Err(format!("normal = [mean, sd] needs sd >= 0, found {sd}"));
                }
            }
            Shape::LogNormal { mean, sd } => {
                finite("lognormal mean", mean)?;
                finite("lognormal sd", sd)?;
                if mean <= 0.0 || sd < 0.0 {
                    return Err(format!(
                        "lognormal = [mean, sd] needs mean > 0 and sd >= 0, found [{mean}, {sd}]"
                    ));
                }
            }
            Shape::Uniform { lo, hi } => {
                finite("uniform lo", lo)?;
                finite("uniform hi", hi)?;
                if hi < lo {
                    return Err(format!(
                        "uniform = [lo, hi] needs lo <= hi, found [{lo}, {hi}]"
                    ));
                }
            }
        }
        if let Some(m) = self.min {
            finite("min", m)?;
        }
        if let Some(m) = self.max {
            finite("max", m)?;
        }
        if let (Some(a), Some(b)) = (self.min, self.max) {
            if b < a {
                return Err(format!("min <= max expected, found min = {a}, max = {b}"));
            }
        }
        let (lo, hi) = self.support();
        if lo > hi {
            return Err(format!(
                "the distribution lies entirely outside [min, max] (support [{lo}, {hi}])"
            ));
        }
        Ok(())
    }

    /// The smallest and largest value a draw can take (after truncation);
    /// for unbounded shapes, mean ± 4 sd stands for the support.
    #[must_use]
    pub fn support(&self) -> (f64, f64) {
        let (lo, hi) = match self.shape {
            Shape::Constant(v) => (v, v),
            Shape::Normal { mean, sd } => (mean - 4.0 * sd, mean + 4.0 * sd),
            Shape::LogNormal { mean, sd } => {
                let (mu, s) = lognormal_params(mean, sd);
                ((mu - 4.0 * s).exp(), (mu + 4.0 * s).exp())
            }
            Shape::Uniform { lo, hi } => (lo, hi),
        };
        let lo = self.min.map_or(lo, |m| lo.max(m));
        let hi = self.max.map_or(hi, |m| hi.min(m));
        (lo, hi)
    }

    /// The central value (mean of the shape, clamped to the bounds).
    #[must_use]
    pub fn center(&self) -> f64 {
        let c = match self.shape {
            Shape::Constant(v) => v,
            Shape::Normal { mean, .. } | Shape::LogNormal { mean, .. } => mean,
            Shape::Uniform { lo, hi } => 0.5 * (lo + hi),
        };
        self.clamp(c)
    }

    fn clamp(&self, v: f64) -> f64 {
        let v = self.min.map_or(v, |m| v.max(m));
        self.max.map_or(v, |m| v.min(m))
    }

    fn inside(&self, v: f64) -> bool {
        self.min.is_none_or(|m| v >= m) && self.max.is_none_or(|m| v <= m)
    }

    /// One draw. A constant consumes no randomness. Call [`Dist::check`]
    /// first; unchecked parameters give an unspecified (but finite-if-valid)
    /// value.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let draw = |rng: &mut R| -> f64 {
            match self.shape {
                Shape::Constant(v) => v,
                Shape::Normal { mean, sd } => Normal::new(mean, sd).map_or(mean, |d| d.sample(rng)),
                Shape::LogNormal { mean, sd } => {
                    let (mu, s) = lognormal_params(mean, sd);
                    LogNormal::new(mu, s).map_or(mean, |d| d.sample(rng))
                }
                Shape::Uniform { lo, hi } => {
                    if hi > lo {
                        Uniform::new_inclusive(lo, hi).map_or(lo, |d| d.sample(rng))
                    } else {
                        lo
                    }
                }
            }
        };
        if let Shape::Constant(v) = self.shape {
            return self.clamp(v);
        }
        let mut v = draw(&mut *rng);
        for _ in 0..64 {
            if self.inside(v) {
                return v;
            }
            v = draw(&mut *rng);
        }
        self.clamp(v)
    }
}

/// `(mu, sigma)` of the underlying normal for a lognormal with the given
/// mean and standard deviation of the value.
fn lognormal_params(mean: f64, sd: f64) -> (f64, f64) {
    let s2 = (1.0 + (sd / mean).powi(2)).ln();
    (mean.ln() - 0.5 * s2, s2.sqrt())
}

impl fmt::Display for Dist {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.shape {
            Shape::Constant(v) => write!(f, "{v}")?,
            Shape::Normal { mean, sd } => write!(f, "normal({mean}, {sd})")?,
            Shape::LogNormal { mean, sd } => write!(f, "lognormal(mean {mean}, sd {sd})")?,
            Shape::Uniform { lo, hi } => write!(f, "uniform({lo}, {hi})")?,
        }
        if self.min.is_some() || self.max.is_some() {
            write!(
                f,
                " in [{}, {}]",
                self.min.map_or("-inf".into(), |v| v.to_string()),
                self.max.map_or("inf".into(), |v| v.to_string())
            )?;
        }
        Ok(())
    }
}

/// The table form, as written in a file.
#[derive(Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DistTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    lognormal: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    uniform: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max: Option<f64>,
}

impl Serialize for Dist {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if let (Shape::Constant(v), None, None) = (self.shape, self.min, self.max) {
            return s.serialize_f64(v);
        }
        let mut t = DistTable {
            min: self.min,
            max: self.max,
            ..DistTable::default()
        };
        match self.shape {
            Shape::Constant(v) => t.value = Some(v),
            Shape::Normal { mean, sd } => t.normal = Some([mean, sd]),
            Shape::LogNormal { mean, sd } => t.lognormal = Some([mean, sd]),
            Shape::Uniform { lo, hi } => t.uniform = Some([lo, hi]),
        }
        t.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Dist {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Dist;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "a number or a table with one of `value`, `normal = [mean, sd]`, \
                     `lognormal = [mean, sd]`, `uniform = [lo, hi]` and optional `min`, `max`",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Dist, E> {
                Ok(Dist::constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Dist, E> {
                Ok(Dist::constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Dist, E> {
                Ok(Dist::constant(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Dist, A::Error> {
                let t = DistTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
                let shapes = [
                    t.value.map(Shape::Constant),
                    t.normal.map(|[mean, sd]| Shape::Normal { mean, sd }),
                    t.lognormal.map(|[mean, sd]| Shape::LogNormal { mean, sd }),
                    t.uniform.map(|[lo, hi]| Shape::Uniform { lo, hi }),
                ];
                let mut given = shapes.into_iter().flatten();
                let shape = given.next().ok_or_else(|| {
                    de::Error::custom(
                        "a distribution needs one of `value`, `normal`, `lognormal`, `uniform`",
                    )
                })?;
                if given.next().is_some() {
                    return Err(de::Error::custom(
                        "a distribution takes only one of `value`, `normal`, `lognormal`, `uniform`",
                    ));
                }
                Ok(Dist {
                    shape,
                    min: t.min,
                    max: t.max,
                })
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[derive(Deserialize, Serialize, PartialEq, Debug)]
    struct W {
        d: Dist,
    }

    fn parse(s: &str) -> Result<Dist, String> {
        toml::from_str::<W>(s)
            .map(|w| w.d)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn parses_every_form() {
        assert_eq!(parse("d = 3").unwrap(), Dist::constant(3.0));
        assert_eq!(parse("d = 0.25").unwrap(), Dist::constant(0.25));
        assert_eq!(
            parse("d = { value = 2.0 }").unwrap().shape,
            Shape::Constant(2.0)
        );
        let d = parse("d = { normal = [300.0, 60.0], min = 100.0, max = 600.0 }").unwrap();
        assert_eq!(
            d.shape,
            Shape::Normal {
                mean: 300.0,
                sd: 60.0
            }
        );
        assert_eq!((d.min, d.max), (Some(100.0), Some(600.0)));
        let d = parse("d = { lognormal = [0.25, 0.05] }").unwrap();
        assert_eq!(
            d.shape,
            Shape::LogNormal {
                mean: 0.25,
                sd: 0.05
            }
        );
        let d = parse("d = { uniform = [1, 2] }").unwrap();
        assert_eq!(d.shape, Shape::Uniform { lo: 1.0, hi: 2.0 });
    }

    #[test]
    fn rejects_bad_forms() {
        let e = parse("d = { gauss = [1.0, 2.0] }").unwrap_err();
        assert!(e.contains("gauss"), "{e}");
        let e = parse("d = { min = 1.0 }").unwrap_err();
        assert!(e.contains("needs one of"), "{e}");
        let e = parse("d = { normal = [1.0, 2.0], uniform = [0.0, 1.0] }").unwrap_err();
        assert!(e.contains("only one"), "{e}");
        let e = parse("d = \"abc\"").unwrap_err();
        assert!(e.contains("a number or a table"), "{e}");
        let e = parse("d = { normal = [1.0] }").unwrap_err();
        assert!(e.contains('2') || e.contains("length"), "{e}");
        // Parsed, but refused by the checks.
        for bad in [
            "d = { normal = [1.0, -2.0] }",
            "d = { lognormal = [0.0, 1.0] }",
            "d = { uniform = [2.0, 1.0] }",
            "d = { normal = [0.0, 1.0], min = 2.0, max = 1.0 }",
            "d = { uniform = [0.0, 1.0], min = 2.0 }",
        ] {
            assert!(parse(bad).unwrap().check().is_err(), "{bad}");
        }
    }

    #[test]
    fn serialises_back_to_the_same() {
        for s in [
            "d = 3.5",
            "d = { value = 2.0, min = 1.0 }",
            "d = { normal = [300.0, 60.0], min = 100.0, max = 600.0 }",
            "d = { lognormal = [0.25, 0.05] }",
            "d = { uniform = [0.1, 0.7] }",
        ] {
            let d = parse(s).unwrap();
            let text = toml::to_string(&W { d }).unwrap();
            assert_eq!(parse(&text).unwrap(), d, "{s} -> {text}");
        }
    }

    #[test]
    fn samples_respect_bounds_and_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let d = parse("d = { normal = [300.0, 100.0], min = 150.0, max = 600.0 }").unwrap();
        let xs: Vec<f64> = (0..4000).map(|_| d.sample(&mut rng)).collect();
        assert!(xs.iter().all(|&x| (150.0..=600.0).contains(&x)));
        assert!(xs.iter().any(|&x| x < 200.0) && xs.iter().any(|&x| x > 450.0));
        let d = parse("d = { lognormal = [0.25, 0.05] }").unwrap();
        let xs: Vec<f64> = (0..20000).map(|_| d.sample(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        assert!((mean - 0.25).abs() < 0.003, "mean {mean}");
        assert!((sd - 0.05).abs() < 0.003, "sd {sd}");
        assert!(xs.iter().all(|&x| x > 0.0));
        let d = parse("d = { uniform = [2.0, 3.0] }").unwrap();
        assert!((0..1000)
            .map(|_| d.sample(&mut rng))
            .all(|x| (2.0..=3.0).contains(&x)));
        // Far-out truncation falls back to clamping, never loops forever.
        let d = parse("d = { normal = [0.0, 1.0], min = 50.0, max = 51.0 }").unwrap();
        assert_eq!(d.sample(&mut rng), 50.0);
    }
}
