//! The plant's channels, named once: the three states `x = (V, gamma, chi)` of eq. (25)
//! and the three actuators `u = (T, n, mu)` of eq. (26), with their names on the wire
//! (`docs/reference.md`: JSON fields, CSV and Arrow columns, FMU variables) and their SI units.
//!
//! [`PerState`] and [`PerActuator`] hold one value per channel; they serialize as
//! `{"V": .., "gamma": .., "chi": ..}` and `{"T": .., "n": .., "mu": ..}` and are indexed
//! by [`State`] and [`Actuator`], so no caller spells a name or counts a position.

use std::ops::{Index, IndexMut};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// What the two kinds of channel ([`State`], [`Actuator`]) both say of themselves.
pub trait Channel: Copy + 'static {
    /// Every channel of the kind, in order.
    const ALL: [Self; 3];
    /// The name on the wire.
    fn name(self) -> &'static str;
    /// The SI unit.
    fn unit(self) -> &'static str;
    /// The paper's symbol.
    fn symbol(self) -> &'static str;
    /// What it is, in words.
    fn description(self) -> &'static str;
}

/// Defines a channel enum and its per-channel container: names, units, serde form,
/// `map`, `zip`, `iter`, indexing and the conversions to and from `Vector3`.
macro_rules! channels {
    (
        $(#[$enum_doc:meta])* enum $channel:ident;
        $(#[$per_doc:meta])* struct $per:ident;
        $( $(#[$variant_doc:meta])* $variant:ident => $field:ident, $name:tt, $unit:tt, $symbol:tt, $description:tt; )*
    ) => {
        $(#[$enum_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $channel {
            $( $(#[$variant_doc])* $variant, )*
        }

        impl $channel {
            /// Every channel, in the order of the paper's vectors.
            pub const ALL: [Self; 3] = [$(Self::$variant),*];

            /// The channel's name on the wire (`docs/reference.md`).
            pub const fn name(self) -> &'static str {
                match self { $(Self::$variant => $name,)* }
            }

            /// The channel's SI unit (`1` when dimensionless).
            pub const fn unit(self) -> &'static str {
                match self { $(Self::$variant => $unit,)* }
            }

            /// The paper's symbol of the channel (Greek letters as such).
            pub const fn symbol(self) -> &'static str {
                match self { $(Self::$variant => $symbol,)* }
            }

            /// What the channel is, in words.
            pub const fn description(self) -> &'static str {
                match self { $(Self::$variant => $description,)* }
            }

            /// The channel's position in the paper's vector (0, 1 or 2).
            pub const fn index(self) -> usize {
                self as usize
            }

            /// The channel named `name` on the wire.
            pub fn named(name: &str) -> Option<Self> {
                Self::ALL.into_iter().find(|c| c.name() == name)
            }
        }

        impl Channel for $channel {
            const ALL: [Self; 3] = $channel::ALL;
            fn name(self) -> &'static str {
                $channel::name(self)
            }
            fn unit(self) -> &'static str {
                $channel::unit(self)
            }
            fn symbol(self) -> &'static str {
                $channel::symbol(self)
            }
            fn description(self) -> &'static str {
                $channel::description(self)
            }
        }

        $(#[$per_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
        #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
        #[serde(deny_unknown_fields)]
        pub struct $per<T> {
            $( #[serde(rename = $name)] pub $field: T, )*
        }

        impl<T> $per<T> {
            /// The value of each channel from `f`.
            pub fn from_fn(mut f: impl FnMut($channel) -> T) -> Self {
                Self { $($field: f($channel::$variant),)* }
            }

            /// `f` of each value.
            pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> $per<U> {
                $per { $($field: f(self.$field),)* }
            }

            /// The values of `self` and `other`, paired channel by channel.
            pub fn zip<U>(self, other: $per<U>) -> $per<(T, U)> {
                $per { $($field: (self.$field, other.$field),)* }
            }

            /// The values by reference.
            pub fn as_ref(&self) -> $per<&T> {
                $per { $($field: &self.$field,)* }
            }

            /// Each channel with its value, in order.
            pub fn iter(&self) -> impl Iterator<Item = ($channel, &T)> {
                [$(($channel::$variant, &self.$field)),*].into_iter()
            }

            /// The values in order.
            pub fn into_array(self) -> [T; 3] {
                [$(self.$field),*]
            }
        }

        impl<T: Clone> $per<T> {
            /// The values in order, cloned.
            pub fn to_array(&self) -> [T; 3] {
                [$(self.$field.clone()),*]
            }
        }

        impl<T> $per<Option<T>> {
            /// Every value, or `None` when one is missing.
            pub fn transpose(self) -> Option<$per<T>> {
                Some($per { $($field: self.$field?,)* })
            }
        }

        impl<T> From<[T; 3]> for $per<T> {
            fn from([$($field),*]: [T; 3]) -> Self {
                Self { $($field,)* }
            }
        }

        impl From<Vector3<f64>> for $per<f64> {
            fn from(v: Vector3<f64>) -> Self {
                Self::from_fn(|c| v[c.index()])
            }
        }

        impl From<$per<f64>> for Vector3<f64> {
            fn from(p: $per<f64>) -> Self {
                Vector3::from(p.into_array())
            }
        }

        impl<T> Index<$channel> for $per<T> {
            type Output = T;
            fn index(&self, c: $channel) -> &T {
                match c { $($channel::$variant => &self.$field,)* }
            }
        }

        impl<T> IndexMut<$channel> for $per<T> {
            fn index_mut(&mut self, c: $channel) -> &mut T {
                match c { $($channel::$variant => &mut self.$field,)* }
            }
        }
    };
}

channels! {
    /// A state of the plant (eq. 25), also a tracked and measured channel.
    enum State;
    /// One value per state channel (SI units, rad for angles).
    struct PerState;
    /// Airspeed V (m/s), state x1.
    V => v, "V", "m/s", "V", "Airspeed";
    /// Flight-path angle gamma (rad), state x2.
    Gamma => gamma, "gamma", "rad", "γ", "Flight-path angle";
    /// Heading angle chi (rad), state x3.
    Chi => chi, "chi", "rad", "χ", "Heading";
}

channels! {
    /// An actuator of the plant (eq. 26), each with its loss-of-effectiveness factor (eq. 2).
    enum Actuator;
    /// One value per actuator.
    struct PerActuator;
    /// Thrust T (N), input u1.
    T => t, "T", "N", "T", "Thrust";
    /// Load factor n (dimensionless), input u2.
    N => n, "n", "1", "n", "Load factor";
    /// Bank angle mu (rad), input u3.
    Mu => mu, "mu", "rad", "μ", "Bank angle";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_units_and_positions_are_those_of_the_paper() {
        assert_eq!(State::ALL.map(State::name), ["V", "gamma", "chi"]);
        assert_eq!(State::ALL.map(State::unit), ["m/s", "rad", "rad"]);
        assert_eq!(Actuator::ALL.map(Actuator::name), ["T", "n", "mu"]);
        assert_eq!(Actuator::ALL.map(Actuator::unit), ["N", "1", "rad"]);
        assert_eq!(Actuator::ALL.map(Actuator::index), [0, 1, 2]);
        assert_eq!(State::named("gamma"), Some(State::Gamma));
        assert_eq!(Actuator::named("sigma"), None);
    }

    #[test]
    fn serde_form_map_zip_iter_and_index() {
        let p = PerState { v: 1.0, gamma: 2.0, chi: 3.0 };
        assert_eq!(serde_json::to_string(&p).unwrap(), r#"{"V":1.0,"gamma":2.0,"chi":3.0}"#);
        assert_eq!(serde_json::from_str::<PerState<f64>>(r#"{"chi":3,"V":1,"gamma":2}"#).unwrap(), p);
        let unknown = serde_json::from_str::<PerState<f64>>(r#"{"V":1,"gamma":2,"chi":3,"psi":4}"#).unwrap_err();
        assert!(unknown.to_string().contains("unknown field `psi`"), "{unknown}");
        let a = PerActuator::from([1, 2, 3]);
        assert_eq!(serde_json::to_string(&a).unwrap(), r#"{"T":1,"n":2,"mu":3}"#);
        assert_eq!(a.map(|x| x * 10)[Actuator::Mu], 30);
        assert_eq!(p.zip(PerState::from([4, 5, 6]))[State::Gamma], (2.0, 5));
        let named: Vec<(&str, f64)> = p.iter().map(|(s, x)| (s.name(), *x)).collect();
        assert_eq!(named, [("V", 1.0), ("gamma", 2.0), ("chi", 3.0)]);
        let mut q = PerState::<f64>::default();
        q[State::Chi] = 3.0;
        assert_eq!(Vector3::from(q), Vector3::new(0.0, 0.0, 3.0));
        assert_eq!(PerState::from(Vector3::new(1.0, 2.0, 3.0)), p);
    }
}
