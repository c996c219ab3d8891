//! The plant's channels, named once: per plant its states and actuators with their names on
//! the wire (`docs/reference.md`: JSON fields, CSV and Arrow columns, FMU variables), SI
//! units, symbols and descriptions ([`PlantChannels`]); the UAV's are the three states
//! `x = (V, gamma, chi)` of eq. (25) and the three actuators `u = (T, n, mu)` of eq. (26).
//!
//! [`State`] and [`Actuator`] are positions in the paper's vectors (0, 1, 2); what they are
//! called is the plant's. The names in force are those of the plant a document is read or
//! written for ([`with_channels`]; the UAV's unless a plant says otherwise), so that
//! [`PerState`] and [`PerActuator`], which hold one value per channel, serialize as
//! `{"V": .., "gamma": .., "chi": ..}` for the UAV and `{"v_x": .., "v_y": .., "v_z": ..}`
//! for the quadrotor, and no caller spells a name or counts a position.

use std::cell::Cell;
use std::fmt;
use std::marker::PhantomData;
use std::ops::{Index, IndexMut};

use nalgebra::Vector3;
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One channel of a plant: its name on the wire, SI unit (`1` when dimensionless), the
/// symbol a figure labels it with, and what it is in words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelInfo {
    /// The name on the wire (`V`, `T`, ...).
    pub name: &'static str,
    /// The SI unit (`1` when dimensionless).
    pub unit: &'static str,
    /// The paper's symbol (Greek letters as such).
    pub symbol: &'static str,
    /// What it is, in words.
    pub description: &'static str,
}

impl ChannelInfo {
    /// The channel `name` in `unit`, labelled `symbol`, described by `description`.
    pub const fn new(name: &'static str, unit: &'static str, symbol: &'static str, description: &'static str) -> Self {
        Self { name, unit, symbol, description }
    }

    /// The unit a figure shows the channel in and the factor from SI to it: angles in degrees.
    pub fn display(&self) -> (&'static str, f64) {
        if self.unit == "rad" {
            ("deg", 180.0 / std::f64::consts::PI)
        } else {
            (self.unit, 1.0)
        }
    }
}

/// The channels of one plant: its states (tracked and measured) and its actuators, each
/// with its loss-of-effectiveness factor (eq. 2), in the order of the paper's vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantChannels {
    /// The plant's name (`uav`, `quadrotor`, ...).
    pub plant: &'static str,
    /// The states `x`, in the order of the paper's vector.
    pub states: [ChannelInfo; 3],
    /// The actuators `u`, in the order of the paper's vector.
    pub actuators: [ChannelInfo; 3],
    state_names: [&'static str; 3],
    actuator_names: [&'static str; 3],
}

/// The most text (bytes of names, units and descriptions) the channels of plant documents
/// keep in a process ([`PlantChannels::intern`]).
pub const MAX_INTERNED_BYTES: usize = 16 << 20;

impl PlantChannels {
    /// The channels of the plant `plant`.
    pub const fn new(plant: &'static str, states: [ChannelInfo; 3], actuators: [ChannelInfo; 3]) -> Self {
        Self {
            plant,
            state_names: [states[0].name, states[1].name, states[2].name],
            actuator_names: [actuators[0].name, actuators[1].name, actuators[2].name],
            states,
            actuators,
        }
    }

    /// The channels of a plant document (its name, states and actuators as `(name, unit,
    /// description)`, the symbol its name), kept for the life of the process as the built-in
    /// plants' are: each distinct set once, at most [`MAX_INTERNED_BYTES`] of text in all
    /// (`None` past that).
    pub fn intern(
        plant: &str,
        states: [(&str, &str, &str); 3],
        actuators: [(&str, &str, &str); 3],
    ) -> Option<&'static Self> {
        use std::collections::HashMap;
        use std::sync::{Mutex, OnceLock, PoisonError};
        type Kept = (HashMap<Vec<String>, &'static PlantChannels>, usize);
        static KEPT: OnceLock<Mutex<Kept>> = OnceLock::new();
        let mut key = vec![plant.to_owned()];
        for (name, unit, description) in states.iter().chain(actuators.iter()) {
            key.extend([name, unit, description].map(|t| (*t).to_owned()));
        }
        let mut kept = KEPT.get_or_init(Default::default).lock().unwrap_or_else(PoisonError::into_inner);
        let (sets, bytes) = &mut *kept;
        if let Some(channels) = sets.get(&key) {
            return Some(channels);
        }
        let size: usize = key.iter().map(String::len).sum();
        if *bytes + size > MAX_INTERNED_BYTES {
            return None;
        }
        *bytes += size;
        let keep = |text: &str| -> &'static str { Box::leak(text.to_owned().into_boxed_str()) };
        let info = |(name, unit, description): (&str, &str, &str)| {
            let name = keep(name);
            ChannelInfo::new(name, keep(unit), name, keep(description))
        };
        let channels: &'static Self =
            Box::leak(Box::new(Self::new(keep(plant), states.map(info), actuators.map(info))));
        sets.insert(key, channels);
        Some(channels)
    }
}

/// The UAV of Section 4 (eq. 25-26): the names every document meant before there were other plants.
pub const UAV: PlantChannels = PlantChannels::new(
    "uav",
    [
        ChannelInfo::new("V", "m/s", "V", "Airspeed"),
        ChannelInfo::new("gamma", "rad", "γ", "Flight-path angle"),
        ChannelInfo::new("chi", "rad", "χ", "Heading"),
    ],
    [
        ChannelInfo::new("T", "N", "T", "Thrust"),
        ChannelInfo::new("n", "1", "n", "Load factor"),
        ChannelInfo::new("mu", "rad", "μ", "Bank angle"),
    ],
);

thread_local! {
    static IN_FORCE: Cell<&'static PlantChannels> = const { Cell::new(&UAV) };
}

/// The channels whose names are in force on this thread: the UAV's, or those of the plant
/// a [`with_channels`] around the caller reads or writes for.
pub fn in_force() -> &'static PlantChannels {
    IN_FORCE.with(Cell::get)
}

/// `f` with the names of `channels` in force (restored afterwards, also on a panic).
pub fn with_channels<R>(channels: &'static PlantChannels, f: impl FnOnce() -> R) -> R {
    struct Restore(&'static PlantChannels);
    impl Drop for Restore {
        fn drop(&mut self) {
            IN_FORCE.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(IN_FORCE.with(|c| c.replace(channels)));
    f()
}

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

/// Defines a channel enum and its per-channel container: names (those in force), serde
/// form, `map`, `zip`, `iter`, indexing and the conversions to and from `Vector3`.
macro_rules! channels {
    (
        $(#[$enum_doc:meta])* enum $channel:ident;
        $(#[$per_doc:meta])* struct $per:ident;
        group $group:ident, $names:ident, $expecting:literal;
        $( $(#[$variant_doc:meta])* $variant:ident => $field:ident, $schema_name:tt; )*
    ) => {
        $(#[$enum_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $channel {
            $( $(#[$variant_doc])* $variant, )*
        }

        impl $channel {
            /// Every channel, in the order of the paper's vectors.
            pub const ALL: [Self; 3] = [$(Self::$variant),*];

            /// What the plant in force says of the channel.
            pub fn info(self) -> &'static ChannelInfo {
                &in_force().$group[self.index()]
            }

            /// The channel's name on the wire (`docs/reference.md`).
            pub fn name(self) -> &'static str {
                self.info().name
            }

            /// The channel's SI unit (`1` when dimensionless).
            pub fn unit(self) -> &'static str {
                self.info().unit
            }

            /// The paper's symbol of the channel (Greek letters as such).
            pub fn symbol(self) -> &'static str {
                self.info().symbol
            }

            /// What the channel is, in words.
            pub fn description(self) -> &'static str {
                self.info().description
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
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
        #[cfg_attr(feature = "openapi", serde(deny_unknown_fields))]
        pub struct $per<T> {
            $( $(#[$variant_doc])* #[cfg_attr(feature = "openapi", schema(rename = $schema_name))] pub $field: T, )*
        }

        /// A map from the names in force to the values, in channel order.
        impl<T: Serialize> Serialize for $per<T> {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let names = &in_force().$names;
                let mut map = serializer.serialize_map(Some(3))?;
                for (name, value) in names.iter().zip(self.as_ref().into_array()) {
                    map.serialize_entry(name, value)?;
                }
                map.end()
            }
        }

        /// Every name in force once, no other.
        impl<'de, T: Deserialize<'de>> Deserialize<'de> for $per<T> {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct PerVisitor<T>(PhantomData<T>);
                impl<'de, T: Deserialize<'de>> Visitor<'de> for PerVisitor<T> {
                    type Value = $per<T>;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str($expecting)
                    }
                    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                        let names: &'static [&'static str; 3] = &in_force().$names;
                        let mut values: [Option<T>; 3] = [None, None, None];
                        while let Some(key) = map.next_key::<std::borrow::Cow<'de, str>>()? {
                            let Some(i) = names.iter().position(|n| *n == key) else {
                                return Err(de::Error::unknown_field(&key, names));
                            };
                            if values[i].is_some() {
                                return Err(de::Error::duplicate_field(names[i]));
                            }
                            values[i] = Some(map.next_value()?);
                        }
                        let [$($field),*] = values;
                        let mut missing = names.iter();
                        Ok($per { $($field: {
                            let name = missing.next().expect("three names");
                            $field.ok_or_else(|| de::Error::missing_field(name))?
                        },)* })
                    }
                }
                deserializer.deserialize_map(PerVisitor(PhantomData))
            }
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
    /// A state of the plant (for the UAV eq. 25), also a tracked and measured channel; the
    /// variants are the UAV's names of the three positions.
    enum State;
    /// One value per state channel (SI units, rad for angles).
    struct PerState;
    group states, state_names, "one value per state of the plant";
    /// State x1 (the UAV's airspeed V).
    V => v, "V";
    /// State x2 (the UAV's flight-path angle gamma).
    Gamma => gamma, "gamma";
    /// State x3 (the UAV's heading chi).
    Chi => chi, "chi";
}

channels! {
    /// An actuator of the plant (for the UAV eq. 26), each with its loss-of-effectiveness
    /// factor (eq. 2); the variants are the UAV's names of the three positions.
    enum Actuator;
    /// One value per actuator.
    struct PerActuator;
    group actuators, actuator_names, "one value per actuator of the plant";
    /// Input u1 (the UAV's thrust T).
    T => t, "T";
    /// Input u2 (the UAV's load factor n).
    N => n, "n";
    /// Input u3 (the UAV's bank angle mu).
    Mu => mu, "mu";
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
