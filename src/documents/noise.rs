//! Measurement noise and bias on the measured plant state (not in the paper).
//!
//! The controller sees `x_meas = x + b + sd * N(0, 1)`, one Gaussian draw per channel at
//! each tick `k / rate` (held until the next tick). Draw `k` comes from ChaCha8 stream
//! `k` of `seed`, so its value is a pure function of `(seed, k)`: continuous and sampled
//! runs, any step size, and a variable-step integrator that stops at
//! [`MeasurementNoise::next_draw`] all see the same samples at the same times.

use std::cell::Cell;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use std::fmt;

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::channels::State;
use crate::error::ValidationError;
use crate::plant::{lift, LoopScalar};

/// Noise of one measured channel (SI units, rad for angles).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct ChannelNoise {
    /// Standard deviation of the Gaussian part.
    pub sd: f64,
    /// Constant bias.
    pub bias: f64,
}

/// The scenario's `noise` section: per measured state, the seed and the draw rate.
// The states are named as the plant's in force (`crate::channels::with_channels`; the UAV's
// `V`, `gamma`, `chi`); every entry is optional.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", serde(deny_unknown_fields, default))]
pub struct Noise {
    /// Noise on the measured airspeed V (m/s).
    #[cfg_attr(feature = "openapi", schema(rename = "V"))]
    pub v: ChannelNoise,
    /// Noise on the measured flight-path angle gamma (rad).
    pub gamma: ChannelNoise,
    /// Noise on the measured heading chi (rad).
    pub chi: ChannelNoise,
    /// Seed of the ChaCha8 draws.
    pub seed: u64,
    /// Draws per second (Hz); each is held until the next.
    pub rate: f64,
}

impl Default for Noise {
    /// No noise, no bias (the paper's measurements), 100 Hz when switched on.
    fn default() -> Self {
        Self {
            v: ChannelNoise::default(),
            gamma: ChannelNoise::default(),
            chi: ChannelNoise::default(),
            seed: 0,
            rate: 100.0,
        }
    }
}

impl Serialize for Noise {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(5))?;
        for (state, channel) in State::ALL.iter().zip(self.channels()) {
            map.serialize_entry(state.name(), &channel)?;
        }
        map.serialize_entry("seed", &self.seed)?;
        map.serialize_entry("rate", &self.rate)?;
        map.end()
    }
}

impl<'de> Deserialize<'de> for Noise {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NoiseVisitor;
        impl<'de> Visitor<'de> for NoiseVisitor {
            type Value = Noise;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("the noise per measured state, `seed` and `rate`")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Noise, A::Error> {
                let mut noise = Noise::default();
                while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
                    match (key.as_ref(), State::named(&key)) {
                        (_, Some(state)) => *noise.channels_mut()[state.index()] = map.next_value()?,
                        ("seed", None) => noise.seed = map.next_value()?,
                        ("rate", None) => noise.rate = map.next_value()?,
                        _ => {
                            let known: Vec<String> = State::ALL
                                .iter()
                                .map(|s| s.name())
                                .chain(["seed", "rate"])
                                .map(|n| format!("`{n}`"))
                                .collect();
                            return Err(de::Error::custom(format!(
                                "unknown field `{key}`, expected one of {}",
                                known.join(", ")
                            )));
                        }
                    }
                }
                Ok(noise)
            }
        }
        deserializer.deserialize_map(NoiseVisitor)
    }
}

impl Noise {
    fn channels_mut(&mut self) -> [&mut ChannelNoise; 3] {
        [&mut self.v, &mut self.gamma, &mut self.chi]
    }

    fn channels(&self) -> [ChannelNoise; 3] {
        [self.v, self.gamma, self.chi]
    }

    /// Whether any channel has noise or bias.
    pub fn is_active(&self) -> bool {
        self.channels().iter().any(|c| c.sd != 0.0 || c.bias != 0.0)
    }

    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), ValidationError> {
        for (state, c) in State::ALL.iter().zip(self.channels()) {
            let name = state.name();
            if !(c.sd.is_finite() && c.sd >= 0.0) {
                return Err(ValidationError::new(
                    &format!("/noise/{name}/sd"),
                    format!("must be a finite number >= 0; got {}", c.sd),
                ));
            }
            if !c.bias.is_finite() {
                return Err(ValidationError::new(&format!("/noise/{name}/bias"), "must be a finite number"));
            }
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return Err(ValidationError::new(
                "/noise/rate",
                format!("must be a finite number > 0 (Hz); got {}", self.rate),
            ));
        }
        Ok(())
    }
}

/// The seeded stream of held noise samples of a run.
#[derive(Debug, Clone)]
pub struct MeasurementNoise {
    noise: Noise,
    active: bool,
    /// The last draw asked for: `(k, sample)`.
    last: Cell<(u64, Vector3<f64>)>,
}

impl MeasurementNoise {
    /// The stream of the scenario's `noise` section, its first draw taken.
    pub fn new(noise: Noise) -> Self {
        let this = Self { noise, active: noise.is_active(), last: Cell::new((0, Vector3::zeros())) };
        this.last.set((0, this.draw(0)));
        this
    }

    /// Index of the tick at or before `t` (a hair of tolerance so that `t = k / rate`
    /// computed in floating point lands on tick `k`).
    fn tick(&self, t: f64) -> u64 {
        (t * self.noise.rate + 1e-9).floor().max(0.0) as u64
    }

    /// Draw `k`: bias plus sd times a standard normal from ChaCha8 stream `k` of the seed.
    fn draw(&self, k: u64) -> Vector3<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.noise.seed);
        rng.set_stream(k);
        let c = self.noise.channels();
        Vector3::from_fn(|i, _| {
            let z: f64 = StandardNormal.sample(&mut rng);
            c[i].bias + c[i].sd * z
        })
    }

    /// The noise held at time `t` (zero when inactive).
    #[inline]
    pub fn at(&self, t: f64) -> Vector3<f64> {
        if !self.active {
            return Vector3::zeros();
        }
        let k = self.tick(t);
        let (last_k, last) = self.last.get();
        if last_k == k {
            return last;
        }
        let sample = self.draw(k);
        self.last.set((k, sample));
        sample
    }

    /// What the controller measures at `t` when the plant is at `x`.
    #[inline]
    pub fn measure<D: LoopScalar>(&self, t: f64, x: &Vector3<D>) -> Vector3<D> {
        if self.active {
            x + lift(&self.at(t))
        } else {
            *x
        }
    }

    /// The next tick strictly after `t`, where the held sample changes (none when inactive).
    pub fn next_draw(&self, t: f64) -> Option<f64> {
        self.active.then(|| (self.tick(t) + 1) as f64 / self.noise.rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy(seed: u64) -> MeasurementNoise {
        MeasurementNoise::new(Noise {
            v: ChannelNoise { sd: 0.2, bias: 1.0 },
            gamma: ChannelNoise { sd: 0.0, bias: -0.01 },
            chi: ChannelNoise { sd: 1e-3, bias: 0.0 },
            seed,
            rate: 100.0,
        })
    }

    #[test]
    fn held_between_ticks_and_a_function_of_seed_and_tick() {
        let a = noisy(3);
        let b = noisy(3);
        // Held over the tick [0.01, 0.02), whatever order the times are asked in.
        assert_eq!(a.at(0.0149), a.at(0.01));
        assert_eq!(a.at(0.0199), a.at(0.01));
        assert_ne!(a.at(0.02), a.at(0.01));
        assert_eq!(b.at(0.03), a.at(0.03), "same seed, same tick");
        assert_eq!(b.at(0.01), a.at(0.01), "asked after a later tick");
        assert_eq!(a.at(3.0 * 0.1), a.at(0.3), "t = k / rate in floating point is tick k");
        assert_ne!(noisy(4).at(0.01), a.at(0.01), "another seed");
        assert_eq!(a.at(0.5)[1], -0.01, "no sd: the bias alone");
        assert_eq!(a.next_draw(0.01), Some(0.02));
        assert_eq!(a.next_draw(0.0151), Some(0.02));
    }

    #[test]
    fn mean_and_sd_of_the_draws() {
        let n = noisy(11);
        let samples: Vec<f64> = (0..20_000).map(|k| n.at(k as f64 / 100.0)[0]).collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let sd = (samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / samples.len() as f64).sqrt();
        assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
        assert!((sd - 0.2).abs() < 0.005, "sd {sd}");
    }

    #[test]
    fn inactive_noise_is_exactly_nothing() {
        let n = MeasurementNoise::new(Noise::default());
        let x = Vector3::new(300.0, 0.1, -0.2);
        assert_eq!(n.measure(1.234, &x), x);
        assert_eq!(n.next_draw(1.0), None);
    }

    #[test]
    fn bad_noise_names_the_field() {
        let bad = Noise { chi: ChannelNoise { sd: -1.0, bias: 0.0 }, ..Noise::default() };
        assert_eq!(bad.validate().unwrap_err().field, "/noise/chi/sd");
        assert_eq!(Noise { rate: 0.0, ..Noise::default() }.validate().unwrap_err().field, "/noise/rate");
    }
}
