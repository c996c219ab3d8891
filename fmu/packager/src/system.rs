//! The closed loop of the paper as a system of the two FMUs, the one description
//! the SSP ([`crate::ssp`]) and OSP ([`crate::osp`]) files are rendered from:
//! its components, the connections (derived from the variable tables: every output
//! of one unit feeds the input of the same name of the other) and the controller
//! designs as parameter sets.

use ftc_fmu::model::Model;
use ftc_fmu::variables::{Causality, Variable};
use ftc_fmu::{FtcController, Plant};

/// The system's name (`ClosedLoop.ssp`, the SSD's system).
pub const NAME: &str = "ClosedLoop";
/// Start, stop and communication step of the paper's run (`docs/model.md` section 5; 1 ms is
/// the step at which the paper's design flies under either master, docs/fmus.md).
pub const START_TIME: f64 = 0.0;
pub const STOP_TIME: f64 = 60.0;
pub const STEP_SIZE: f64 = 0.001;

/// One FMU instance of the system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// Instance name (SSD element, OSP simulator).
    pub name: &'static str,
    /// The FMU's `modelIdentifier`; its archive is `<identifier>.fmu`.
    pub identifier: &'static str,
    pub variables: &'static [Variable],
}

impl Component {
    fn of<M: Model>(name: &'static str) -> Self {
        Component { name, identifier: M::IDENTIFIER, variables: M::VARIABLES }
    }

    pub fn fmu_file(&self) -> String {
        format!("{}.fmu", self.identifier)
    }

    fn variable(&self, name: &str, causality: Causality) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name && v.causality == causality)
    }
}

/// The plant first: its outputs depend on no input, so a Gauss-Seidel master that
/// follows this order and the connections in order is the core's sampled mode.
pub fn components() -> [Component; 2] {
    [Component::of::<Plant>("plant"), Component::of::<FtcController>("controller")]
}

/// An output of one component wired to the input of the same name of another.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Connection {
    pub from: Component,
    pub to: Component,
    /// The output (its name is also the input's name).
    pub variable: &'static Variable,
}

/// Every output feeding the input of the same name of the other component: the
/// six connections V gamma chi (plant to controller) and T n mu (controller to plant).
pub fn connections() -> Vec<Connection> {
    let units = components();
    let mut out = Vec::new();
    for from in units {
        for to in units.into_iter().filter(|to| to.name != from.name) {
            for variable in from.variables.iter().filter(|v| v.causality == Causality::Output) {
                if to.variable(variable.name, Causality::Input).is_some() {
                    out.push(Connection { from, to, variable });
                }
            }
        }
    }
    out
}

/// Whether an input of `component` is fed by a connection.
pub fn is_connected(component: &Component, input: &Variable) -> bool {
    connections().iter().any(|c| c.to.name == component.name && c.variable.name == input.name)
}

/// A controller design: a named parameter set of the `controller` component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// File stem of the `.ssv` and the SSP parameter set's name.
    pub name: &'static str,
    pub description: &'static str,
    /// Parameters that differ from the start values (by name, values as stored).
    pub settings: &'static [(&'static str, f64)],
}

/// The designs shipped as parameter sets; the first one is the default bound in
/// the SSD and written as the OSP initial values ([`Design::parameters`] refuses a
/// setting that names no parameter).
pub const DESIGNS: [Design; 3] = [
    Design { name: "paper", description: "The paper's design (Section 4): its gains, unbounded sliding gain m", settings: &[] },
    Design {
        name: "sampled-bounded",
        description: "The paper's gains with the sliding gain bounded, m_max = 0.3 (not in the paper): flies Gauss-Seidel up to 10 ms, Jacobi up to 20 ms",
        settings: &[("m_max", 0.3)],
    },
    Design {
        name: "robust",
        description: "The robust design (controller design = 1): bounded m, command limits with anti-windup, LOE estimation from the delivered command, measurement extrapolated over the communication step; flies 1-20 ms under Gauss-Seidel and libcosim",
        settings: &[("design", 1.0)],
    },
];

impl Design {
    /// The component the design parameterizes.
    pub fn component() -> Component {
        components()[1]
    }

    /// Every parameter of the controller with its value in this design.
    pub fn parameters(&self) -> Result<Vec<(&'static Variable, f64)>, String> {
        let table = Self::component().variables;
        for (name, value) in self.settings {
            let var =
                table.iter().find(|v| v.name == *name && v.causality == Causality::Parameter).ok_or_else(|| {
                    format!("design `{}`: `{name}` is no parameter of {}", self.name, Self::component().identifier)
                })?;
            if let Some(reason) = var.reject(*value) {
                return Err(format!("design `{}`: {reason}", self.name));
            }
        }
        Ok(table
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .map(|v| (v, self.settings.iter().find(|(n, _)| *n == v.name).map_or(v.start, |(_, value)| *value)))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_connections_close_the_loop() {
        let wires: Vec<String> =
            connections().iter().map(|c| format!("{}.{}>{}", c.from.name, c.variable.name, c.to.name)).collect();
        assert_eq!(
            wires,
            [
                "plant.V>controller",
                "plant.gamma>controller",
                "plant.chi>controller",
                "controller.T>plant",
                "controller.n>plant",
                "controller.mu>plant"
            ]
        );
        let plant = components()[0];
        let sigma_t = plant.variable("sigma_T", Causality::Input).unwrap();
        assert!(!is_connected(&plant, sigma_t), "the LOE inputs stay at their start values");
    }

    #[test]
    fn designs_name_controller_parameters() {
        let bounded = DESIGNS[1].parameters().unwrap();
        assert_eq!(bounded.iter().find(|(v, _)| v.name == "m_max").unwrap().1, 0.3);
        let paper = DESIGNS[0].parameters().unwrap();
        assert!(paper.iter().all(|(v, value)| *value == v.start));
        assert_eq!(
            paper.len(),
            FtcController::VARIABLES.iter().filter(|v| v.causality == Causality::Parameter).count()
        );
        let robust = DESIGNS[2].parameters().unwrap();
        assert_eq!(robust.iter().find(|(v, _)| v.name == "design").unwrap().1, 1.0);
        let unknown = Design { name: "other", description: "", settings: &[("no_such_gain", 1.0)] };
        assert_eq!(
            unknown.parameters().unwrap_err(),
            "design `other`: `no_such_gain` is no parameter of FtcController"
        );
        let negative = Design { name: "x", description: "", settings: &[("m_max", -1.0)] };
        assert!(negative.parameters().unwrap_err().contains("m_max = -1 is outside"));
    }
}
