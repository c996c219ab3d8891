//! The result of a run (`docs/reference.md`): status, columnar trajectories, units, metrics.

use std::io::{self, Write};

use nalgebra::Vector3;
use serde::de::Error as _;
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use std::borrow::Cow;

use crate::adaptive::SolverStats;
use crate::channels::{in_force, with_channels, PlantChannels, UAV};
use crate::metrics::Metrics;
use crate::plants::BuiltIn;

/// Every output signal: name, unit, description. The order is the column order.
pub const SIGNALS: [(&str, &str, &str); 31] = [
    ("V", "m/s", "airspeed V"),
    ("gamma", "rad", "flight-path angle gamma"),
    ("chi", "rad", "heading angle chi"),
    ("V_m", "m/s", "airspeed reference model output"),
    ("gamma_m", "rad", "flight-path angle reference model output"),
    ("chi_m", "rad", "heading reference model output"),
    ("r_V", "m/s", "airspeed reference input"),
    ("r_gamma", "rad", "flight-path angle reference input"),
    ("r_chi", "rad", "heading reference input"),
    ("T", "N", "commanded thrust"),
    ("n", "1", "commanded load factor"),
    ("mu", "rad", "commanded bank angle"),
    ("sigma_T", "1", "true LOE factor of the thrust"),
    ("sigma_n", "1", "true LOE factor of the load factor"),
    ("sigma_mu", "1", "true LOE factor of the bank angle"),
    ("sigma_hat_T", "1", "estimated LOE factor of the thrust"),
    ("sigma_hat_n", "1", "estimated LOE factor of the load factor"),
    ("sigma_hat_mu", "1", "estimated LOE factor of the bank angle"),
    ("V_hat", "m/s", "auxiliary system airspeed"),
    ("gamma_hat", "rad", "auxiliary system flight-path angle"),
    ("chi_hat", "rad", "auxiliary system heading"),
    ("m", "1", "adaptive sliding gain"),
    ("V_meas", "m/s", "airspeed as the controller measures it (with noise and bias)"),
    ("gamma_meas", "rad", "flight-path angle as the controller measures it"),
    ("chi_meas", "rad", "heading as the controller measures it"),
    ("fault_T", "1", "fault flag of the thrust (1 = detected, see gains.fdi)"),
    ("fault_n", "1", "fault flag of the load factor (1 = detected)"),
    ("fault_mu", "1", "fault flag of the bank angle (1 = detected)"),
    ("r_gov_V", "m/s", "governed airspeed command the reference model follows (r_V without gains.governor)"),
    ("r_gov_gamma", "rad", "governed flight-path angle command (r_gamma without gains.governor)"),
    ("r_gov_chi", "rad", "governed heading command (r_chi without gains.governor)"),
];

/// One output signal of a plant: name, unit, description.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SignalInfo {
    /// The column's name (`V`, `sigma_hat_T`, ...).
    pub name: Cow<'static, str>,
    /// Its SI unit (`m/s`, `rad`, `N`; `1` when dimensionless).
    pub unit: &'static str,
    /// What it is, in words.
    pub description: Cow<'static, str>,
}

/// The output signals of the plant of `channels`, in [`SIGNALS`] order: the UAV's are
/// [`SIGNALS`]; any other plant's are named after its channels the same way (`<state>`,
/// `<state>_m`, `r_<state>`, `<actuator>`, `sigma_<actuator>`, ..., `r_gov_<state>`).
pub fn signal_table(channels: &PlantChannels) -> Vec<SignalInfo> {
    if channels == &UAV {
        return SIGNALS
            .iter()
            .map(|&(name, unit, description)| SignalInfo { name: name.into(), unit, description: description.into() })
            .collect();
    }
    let states = |name: fn(&str) -> String, description: fn(&str) -> String| {
        channels.states.iter().map(move |c| SignalInfo {
            name: name(c.name).into(),
            unit: c.unit,
            description: description(&c.description.to_lowercase()).into(),
        })
    };
    let actuators = |name: fn(&str) -> String, unit: Option<&'static str>, description: fn(&str) -> String| {
        channels.actuators.iter().map(move |c| SignalInfo {
            name: name(c.name).into(),
            unit: unit.unwrap_or(c.unit),
            description: description(&c.description.to_lowercase()).into(),
        })
    };
    let sliding = SignalInfo { name: "m".into(), unit: "1", description: "adaptive sliding gain".into() };
    let table: Vec<SignalInfo> = states(|s| s.to_owned(), |d| d.to_owned())
        .chain(states(|s| format!("{s}_m"), |d| format!("{d} reference model output")))
        .chain(states(|s| format!("r_{s}"), |d| format!("{d} reference input")))
        .chain(actuators(|a| a.to_owned(), None, |d| format!("commanded {d}")))
        .chain(actuators(|a| format!("sigma_{a}"), Some("1"), |d| format!("true LOE factor of the {d}")))
        .chain(actuators(|a| format!("sigma_hat_{a}"), Some("1"), |d| format!("estimated LOE factor of the {d}")))
        .chain(states(|s| format!("{s}_hat"), |d| format!("auxiliary system {d}")))
        .chain(std::iter::once(sliding))
        .chain(states(|s| format!("{s}_meas"), |d| format!("{d} as the controller measures it")))
        .chain(actuators(|a| format!("fault_{a}"), Some("1"), |d| format!("fault flag of the {d} (1 = detected)")))
        .chain(states(|s| format!("r_gov_{s}"), |d| format!("governed {d} command")))
        .collect();
    debug_assert_eq!(table.len(), SIGNALS.len());
    table
}

/// The position of the signal `name` in [`SIGNALS`] (a compile-time error in a constant
/// when there is none).
pub const fn signal_index(name: &str) -> usize {
    let mut i = 0;
    while i < SIGNALS.len() {
        let (a, b) = (SIGNALS[i].0.as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut k = 0;
            while k < a.len() && a[k] == b[k] {
                k += 1;
            }
            if k == a.len() {
                return i;
            }
        }
        i += 1;
    }
    panic!("no such signal")
}

/// The first of the three columns of each per-state or per-actuator quantity of a
/// [`Sample`], in [`crate::channels::State`] or [`crate::channels::Actuator`] order.
pub mod column {
    use super::signal_index;
    /// The plant's state `x` (eq. 1).
    pub const X: usize = signal_index("V");
    /// The reference models' output `x_m` (eq. 5).
    pub const X_M: usize = signal_index("V_m");
    /// The commands `r` the reference models follow (eq. 5).
    pub const R: usize = signal_index("r_V");
    /// The controller's command `u` (eq. 21).
    pub const U: usize = signal_index("T");
    /// The true LOE factors `sigma` (eq. 2).
    pub const SIGMA: usize = signal_index("sigma_T");
    /// The auxiliary system's estimates `sigma^` (eq. 9).
    pub const SIGMA_HAT: usize = signal_index("sigma_hat_T");
    /// The auxiliary system's state `x^` (eq. 8).
    pub const X_HAT: usize = signal_index("V_hat");
    /// The state as the controller measures it (noise and bias).
    pub const X_MEAS: usize = signal_index("V_meas");
    /// The fault flags (1 = detected, [`crate::fdi`]).
    pub const FAULT: usize = signal_index("fault_T");
    /// The governed commands ([`crate::governor`]).
    pub const R_GOV: usize = signal_index("r_gov_V");
    /// The adaptive sliding gain (one column).
    pub const M: usize = signal_index("m");

    /// The names of the three columns of the group that starts at `first` (one of the
    /// constants above).
    pub const fn names(first: usize) -> [&'static str; 3] {
        [super::SIGNALS[first].0, super::SIGNALS[first + 1].0, super::SIGNALS[first + 2].0]
    }
}

/// One sample of the closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// The plant's state `x` (eq. 1).
    pub x: Vector3<f64>,
    /// The reference models' output `x_m` (eq. 5).
    pub x_m: Vector3<f64>,
    /// The commands `r` the reference models follow.
    pub r: Vector3<f64>,
    /// The controller's command `u` (eq. 21).
    pub u: Vector3<f64>,
    /// The true LOE factors `sigma` (eq. 2).
    pub sigma: Vector3<f64>,
    /// The estimated LOE factors `sigma^` (eq. 9).
    pub sigma_hat: Vector3<f64>,
    /// The auxiliary system's state `x^` (eq. 8).
    pub x_hat: Vector3<f64>,
    /// The adaptive sliding gain `m` (eq. 11).
    pub m: f64,
    /// The state the controller measured.
    pub x_meas: Vector3<f64>,
    /// The fault flags `[T, n, mu]` ([`crate::fdi`]).
    pub fault: [bool; 3],
    /// The governed commands `[r_gov_V, r_gov_gamma, r_gov_chi]` ([`crate::governor`]).
    pub r_gov: Vector3<f64>,
}

impl Sample {
    /// The values in [`SIGNALS`] order.
    pub fn values(&self) -> [f64; SIGNALS.len()] {
        use column::*;
        let mut v = [0.0; SIGNALS.len()];
        let vectors = [
            (X, self.x),
            (X_M, self.x_m),
            (R, self.r),
            (U, self.u),
            (SIGMA, self.sigma),
            (SIGMA_HAT, self.sigma_hat),
            (X_HAT, self.x_hat),
            (X_MEAS, self.x_meas),
            (R_GOV, self.r_gov),
        ];
        for (first, vec) in vectors {
            v[first..first + 3].copy_from_slice(vec.as_slice());
        }
        v[M] = self.m;
        for (slot, flag) in v[FAULT..FAULT + 3].iter_mut().zip(self.fault) {
            *slot = f64::from(u8::from(flag));
        }
        v
    }
}

/// The receiver of a run's output samples, called as the run computes them: the hook
/// through which a result is streamed (Arrow batches over HTTP) instead of collected.
pub trait SampleSink {
    /// One sample: its time and the values in [`SIGNALS`] order. An error stops the run
    /// (the receiver has gone: no one wants the rest).
    fn sample(&mut self, t: f64, values: &[f64; SIGNALS.len()]) -> Result<(), Cancelled>;
}

impl<S: SampleSink + ?Sized> SampleSink for &mut S {
    fn sample(&mut self, t: f64, values: &[f64; SIGNALS.len()]) -> Result<(), Cancelled> {
        (**self).sample(t, values)
    }
}

/// A run stopped because its [`SampleSink`] refused a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the run was cancelled: the receiver of its samples has gone")]
pub struct Cancelled;

/// The samples of a run kept in memory: what [`SimResult`] holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// The samples, one column per signal.
    pub signals: Trajectories,
}

impl Recording {
    /// An empty recording with room for `samples` samples.
    pub fn with_capacity(samples: usize) -> Self {
        Self { time: Vec::with_capacity(samples), signals: Trajectories::with_capacity(samples) }
    }
}

impl SampleSink for Recording {
    fn sample(&mut self, t: f64, values: &[f64; SIGNALS.len()]) -> Result<(), Cancelled> {
        self.time.push(t);
        self.signals.push(values);
        Ok(())
    }
}

/// Everything a run returns besides its samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Whether the run reached its end.
    pub status: Status,
    /// Time at which the run stopped, when it diverged (s).
    pub diverged_at: Option<f64>,
    /// Why it diverged.
    pub message: Option<String>,
    /// The tracking and estimation metrics.
    pub metrics: Metrics,
    /// Steps of the integration (sampled mode: the communication steps).
    pub solver_stats: SolverStats,
}

impl RunSummary {
    /// The result of a run of the plant of `plant` whose samples are in `recording`.
    pub fn with_samples(self, recording: Recording, plant: &'static PlantChannels) -> SimResult {
        let Self { status, diverged_at, message, metrics, solver_stats } = self;
        SimResult {
            plant,
            status,
            diverged_at,
            message,
            time: recording.time,
            signals: recording.signals,
            units: Units,
            metrics,
            solver_stats,
        }
    }
}

/// Whether the run reached its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The run reached its end time.
    Completed,
    /// The run stopped at a non-finite or singular state (`docs/model.md` section 1).
    Diverged,
}

/// Columnar trajectories in [`SIGNALS`] order; JSON: `{name: [values]}`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectories {
    columns: Vec<Vec<f64>>,
}

impl Trajectories {
    /// Empty columns with room for `samples` samples each.
    pub fn with_capacity(samples: usize) -> Self {
        Self { columns: SIGNALS.iter().map(|_| Vec::with_capacity(samples)).collect() }
    }

    /// Appends one sample, its values in [`SIGNALS`] order.
    pub fn push(&mut self, values: &[f64; SIGNALS.len()]) {
        for (column, v) in self.columns.iter_mut().zip(values) {
            column.push(*v);
        }
    }

    /// The samples of the signal called `name`.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        SIGNALS.iter().position(|(n, ..)| *n == name).map(|i| self.columns[i].as_slice())
    }

    /// The samples of the signal at `index` in [`SIGNALS`] (see [`column`](mod@column)).
    pub fn column(&self, index: usize) -> &[f64] {
        &self.columns[index]
    }

    /// The columns by value, in [`SIGNALS`] order: what a caller hands on without a copy
    /// (the Python package gives them to numpy).
    pub fn into_columns(self) -> Vec<Vec<f64>> {
        self.columns
    }
}

/// Named after the channels in force ([`crate::channels::with_channels`]).
impl Serialize for Trajectories {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(SIGNALS.len()))?;
        for (signal, column) in signal_table(in_force()).iter().zip(&self.columns) {
            map.serialize_entry(&signal.name, column)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Trajectories {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let mut map = std::collections::HashMap::<String, Vec<f64>>::deserialize(deserializer)?;
        let columns = SIGNALS
            .iter()
            .map(|(name, ..)| map.remove(*name).ok_or_else(|| D::Error::custom(format!("missing signal `{name}`"))))
            .collect::<Result<_, _>>()?;
        Ok(Self { columns })
    }
}

/// The unit of every signal; JSON: `{name: unit}`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Units;

impl Serialize for Units {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(SIGNALS.len() + 1))?;
        map.serialize_entry("time", "s")?;
        for signal in signal_table(in_force()) {
            map.serialize_entry(&signal.name, signal.unit)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Units {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        serde::de::IgnoredAny::deserialize(deserializer)?;
        Ok(Units)
    }
}

/// The outcome of one closed-loop run.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SimResult {
    /// The plant flown (only in a result of another plant than the UAV: the UAV's results
    /// are what they always were); its channels name the signals and the metrics.
    #[serde(default = "uav", deserialize_with = "plant_named")]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<String>, required = false))]
    pub plant: &'static PlantChannels,
    /// Whether the run reached its end.
    pub status: Status,
    /// Time at which the run stopped, when it diverged (s).
    #[cfg_attr(feature = "openapi", schema(required = true))]
    pub diverged_at: Option<f64>,
    /// Why it diverged.
    #[cfg_attr(feature = "openapi", schema(required = true))]
    pub message: Option<String>,
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Columnar trajectories: one array per signal of the run's plant, one value per sample
    /// (aligned with `time`).
    pub signals: Trajectories,
    /// The unit of `time` and of every signal of the run's plant.
    pub units: Units,
    /// The metrics of the run, over `e = x - x_m`.
    pub metrics: Metrics,
    /// Steps of the integration (sampled mode: the communication steps).
    pub solver_stats: SolverStats,
}

fn uav() -> &'static PlantChannels {
    &UAV
}

fn plant_named<'de, D: Deserializer<'de>>(deserializer: D) -> Result<&'static PlantChannels, D::Error> {
    let name = String::deserialize(deserializer)?;
    BuiltIn::ALL
        .into_iter()
        .find(|c| c.plant == name)
        .ok_or_else(|| D::Error::custom(format!("unknown plant `{name}`")))
}

/// The fields in order, named after the result's plant ([`crate::channels::with_channels`]);
/// `plant` first where it is not the UAV.
impl Serialize for SimResult {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        with_channels(self.plant, || {
            let mut map = serializer.serialize_map(None)?;
            if self.plant != &UAV {
                map.serialize_entry("plant", self.plant.plant)?;
            }
            map.serialize_entry("status", &self.status)?;
            map.serialize_entry("diverged_at", &self.diverged_at)?;
            map.serialize_entry("message", &self.message)?;
            map.serialize_entry("time", &self.time)?;
            map.serialize_entry("signals", &self.signals)?;
            map.serialize_entry("units", &self.units)?;
            map.serialize_entry("metrics", &self.metrics)?;
            map.serialize_entry("solver_stats", &self.solver_stats)?;
            map.end()
        })
    }
}

/// OpenAPI schemas of the hand-serialized maps: one required property per signal of the
/// run's plant, `anyOf` one object per built-in plant ([`signal_table`]).
#[cfg(feature = "openapi")]
mod schema {
    use utoipa::openapi::schema::{
        AdditionalProperties, AnyOfBuilder, ArrayBuilder, KnownFormat, ObjectBuilder, Schema, SchemaFormat, Type,
    };
    use utoipa::openapi::RefOr;
    use utoipa::{PartialSchema, ToSchema};

    use super::{signal_table, SignalInfo, Trajectories, Units};
    use crate::plants::BuiltIn;

    /// For every built-in plant an object with exactly the properties `property` gives its
    /// signals, all required, and the properties `first` before them.
    fn per_plant(
        description: &str,
        first: impl Fn() -> Vec<(String, Schema)>,
        property: impl Fn(&SignalInfo) -> Schema,
    ) -> RefOr<Schema> {
        let objects = BuiltIn::ALL.iter().map(|channels| {
            let signals = signal_table(channels);
            let properties = first().into_iter().chain(signals.iter().map(|s| (s.name.to_string(), property(s))));
            let object = ObjectBuilder::new()
                .title(Some(channels.plant))
                .additional_properties(Some(AdditionalProperties::FreeForm(false)));
            let object =
                properties.fold(object, |object, (name, schema)| object.property(name.clone(), schema).required(name));
            Schema::Object(object.build())
        });
        let any_of = objects.fold(AnyOfBuilder::new(), AnyOfBuilder::item).description(Some(description));
        Schema::from(any_of.build()).into()
    }

    impl PartialSchema for Trajectories {
        fn schema() -> RefOr<Schema> {
            per_plant(
                "Columnar trajectories: one array per signal of the run's plant, one value per sample (aligned with `time`).",
                Vec::new,
                |signal| {
                    let number =
                        ObjectBuilder::new().schema_type(Type::Number).format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)));
                    let column = ArrayBuilder::new().items(number).description(Some(format!("{} ({})", signal.description, signal.unit)));
                    column.build().into()
                },
            )
        }
    }

    impl ToSchema for Trajectories {}

    /// A string property with the one value `unit`.
    fn unit(unit: &str) -> Schema {
        ObjectBuilder::new().schema_type(Type::String).enum_values(Some([unit])).build().into()
    }

    impl PartialSchema for Units {
        fn schema() -> RefOr<Schema> {
            per_plant(
                "The unit of `time` and of every signal of the run's plant.",
                || vec![("time".to_owned(), unit("s"))],
                |signal| unit(signal.unit),
            )
        }
    }

    impl ToSchema for Units {}
}

impl SimResult {
    /// Everything but the samples.
    pub fn summary(&self) -> RunSummary {
        RunSummary {
            status: self.status,
            diverged_at: self.diverged_at,
            message: self.message.clone(),
            metrics: self.metrics.clone(),
            solver_stats: self.solver_stats,
        }
    }

    /// The samples of the signal called `name` among the plant's signals ([`signal_table`]).
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        let index = signal_table(self.plant).iter().position(|s| s.name == name)?;
        Some(self.signals.column(index))
    }

    /// CSV: one header line `"time","V",...` (the plant's signals), then one row per sample.
    pub fn write_csv(&self, mut out: impl Write) -> io::Result<()> {
        let mut line = String::from("\"time\"");
        for signal in signal_table(self.plant) {
            line.push_str(",\"");
            line.push_str(&signal.name);
            line.push('"');
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
        let mut buf = ryu::Buffer::new();
        for (i, t) in self.time.iter().enumerate() {
            line.clear();
            line.push_str(buf.format(*t));
            for column in &self.signals.columns {
                line.push(',');
                line.push_str(buf.format(column[i]));
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channels::{Actuator, State};

    #[test]
    fn each_group_of_columns_holds_its_channels_in_order() {
        let names = |first: usize| [0, 1, 2].map(|i| SIGNALS[first + i].0.to_owned());
        let states = |f: &dyn Fn(&str) -> String| State::ALL.map(|s| f(s.name()));
        let actuators = |f: &dyn Fn(&str) -> String| Actuator::ALL.map(|a| f(a.name()));
        assert_eq!(names(column::X), states(&|s| s.to_owned()));
        assert_eq!(names(column::X_M), states(&|s| format!("{s}_m")));
        assert_eq!(names(column::R), states(&|s| format!("r_{s}")));
        assert_eq!(names(column::X_HAT), states(&|s| format!("{s}_hat")));
        assert_eq!(names(column::X_MEAS), states(&|s| format!("{s}_meas")));
        assert_eq!(names(column::R_GOV), states(&|s| format!("r_gov_{s}")));
        assert_eq!(names(column::U), actuators(&|a| a.to_owned()));
        assert_eq!(names(column::SIGMA), actuators(&|a| format!("sigma_{a}")));
        assert_eq!(names(column::SIGMA_HAT), actuators(&|a| format!("sigma_hat_{a}")));
        assert_eq!(names(column::FAULT), actuators(&|a| format!("fault_{a}")));
        assert_eq!(SIGNALS[column::M].0, "m");
    }
}
