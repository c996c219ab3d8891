//! The FMI 2.0 and FMI 3.0 `modelDescription.xml` and `documentation/index.html`
//! of a model, all generated from its variable table. Both declare Model Exchange
//! and Co-Simulation.

use std::fmt::Write;

use ftc_fmu::instance::LOG_CATEGORIES;
use ftc_fmu::model::{instantiation_token, Model};
use ftc_fmu::variables::{derivatives, states, Causality, Type, Unit, Variable};

const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Which masters, steps and settings the two FMUs fly under (measured; see docs/fmus.md).
pub const STABILITY: &str = "<h2>Communication step</h2>\
    <p>The closed loop is a sampled-data loop: the control is held over each communication step. Measured on the \
    paper's scenario (<code>scenario</code> = 1, 60 s, <code>step</code> = 1 ms; RMS heading error):</p><ul>\
    <li><b>Gauss-Seidel</b> master (the controller reads the plant output of the same communication point, then the \
    plant reads the control): flies at 0.5 ms (0.063 deg) and 1 ms (0.13 deg) with the paper's unbounded sliding \
    gain m; 2, 5 and 10 ms diverge. With <code>m_max</code> = 0.3 it flies at 2 ms (0.37 deg), 5 ms (1.1 deg) and \
    10 ms (2.1 deg); 20 ms diverges.</li>\
    <li><b>Jacobi</b> master (libcosim's fixed-step algorithm: all units step in parallel, outputs read right after \
    each step, so the plant holds a control computed one step earlier): flies at 0.5 and 1 ms (0.13 deg) with the \
    unbounded m, diverges at 2 ms and above; with <code>m_max</code> = 0.3 it flies from 1 to 20 ms \
    (0.35 deg at 2 ms, 1.6 deg at 10 ms, 2.5 deg at 20 ms).</li></ul>\
    <p>sigma^ converges to the true loss-of-effectiveness factors in every run that flies. The loop diverges \
    because the adaptive sliding gain m of eq. (11) grows on the sampling artefacts of the estimation error; \
    bounding it (<code>m_max</code>, not in the paper) is the remedy. The controller integrates its auxiliary \
    system with the control it last handed out, the one the plant holds, whatever the master's ordering.</p>";

pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

pub(crate) fn value(var: &Variable, v: f64) -> String {
    match var.ty {
        Type::Real => format!("{v:?}"),
        Type::Integer => format!("{}", v as i64),
        Type::Boolean => (v != 0.0).to_string(),
    }
}

fn units_of(table: &[Variable]) -> Vec<Unit> {
    Unit::ALL.into_iter().filter(|u| table.iter().any(|v| v.unit == Some(*u))).collect()
}

/// The FMI 2.0 element `<Real .../>`, `<Integer .../>` or `<Boolean .../>` of a variable.
fn type_element(table: &[Variable], var: &Variable) -> String {
    let derivative = var.derivative_of.map_or(String::new(), |of| format!(" derivative=\"{}\"", index2(table, of)));
    format!("<{:?}{}{derivative}/>", var.ty, value_attributes(var))
}

pub(crate) fn causality(var: &Variable) -> &'static str {
    match var.causality {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The list of `dependencies="..."`, each variable named by `number` (FMI 2.0: its
/// index, FMI 3.0: its value reference).
fn dependencies(var: &Variable, number: impl Fn(usize) -> usize) -> String {
    var.depends_on.iter().map(|&vr| number(vr).to_string()).collect::<Vec<_>>().join(" ")
}

/// The FMI 2.0 index of a variable: its 1-based position among the `<ScalarVariable>`
/// elements, which leave out the independent variable.
fn index2(table: &[Variable], vr: usize) -> usize {
    1 + table[..vr].iter().filter(|v| v.causality != Causality::Independent).count()
}

/// Outputs, state derivatives, and the initial unknowns (outputs, calculated
/// states, derivatives), each in value-reference order.
struct Structure {
    outputs: Vec<usize>,
    derivatives: Vec<usize>,
    initial_unknowns: Vec<usize>,
}

fn structure(table: &[Variable]) -> Structure {
    let outputs: Vec<usize> = (0..table.len()).filter(|&vr| table[vr].causality == Causality::Output).collect();
    let derivatives: Vec<usize> = derivatives(table).collect();
    let states = states(table);
    let initial_unknowns =
        (0..table.len()).filter(|vr| outputs.contains(vr) || derivatives.contains(vr) || states.contains(vr)).collect();
    Structure { outputs, derivatives, initial_unknowns }
}

/// The XML header comment and the `<UnitDefinitions>` and `<LogCategories>` both versions share.
fn units_and_categories(xml: &mut String, table: &[Variable]) {
    writeln!(xml, "  <UnitDefinitions>").unwrap();
    for unit in units_of(table) {
        let base: String = unit.base().iter().map(|(name, exp)| format!(" {name}=\"{exp}\"")).collect();
        let display = unit
            .display()
            .map_or(String::new(), |(name, factor)| format!("<DisplayUnit name=\"{name}\" factor=\"{factor:?}\"/>"));
        writeln!(xml, "    <Unit name=\"{}\"><BaseUnit{base}/>{display}</Unit>", unit.name()).unwrap();
    }
    writeln!(xml, "  </UnitDefinitions>").unwrap();
    writeln!(xml, "  <LogCategories>").unwrap();
    for (name, description) in LOG_CATEGORIES {
        writeln!(xml, "    <Category name=\"{name}\" description=\"{}\"/>", escape(description)).unwrap();
    }
    writeln!(xml, "  </LogCategories>").unwrap();
    writeln!(xml, "  <DefaultExperiment startTime=\"0.0\" stopTime=\"60.0\" stepSize=\"0.001\"/>").unwrap();
}

/// The attributes `start`, `min`, `max`, `unit`, `displayUnit` of a variable.
fn value_attributes(var: &Variable) -> String {
    let mut attrs = String::new();
    if var.has_start() {
        write!(attrs, " start=\"{}\"", value(var, var.start)).unwrap();
    }
    for (name, bound) in [("min", var.min), ("max", var.max)] {
        if let Some(b) = bound.filter(|_| var.ty != Type::Boolean) {
            write!(attrs, " {name}=\"{}\"", value(var, b)).unwrap();
        }
    }
    if let Some(unit) = var.unit {
        write!(attrs, " unit=\"{}\"", unit.name()).unwrap();
        if let Some((display, _)) = unit.display() {
            write!(attrs, " displayUnit=\"{display}\"").unwrap();
        }
    }
    attrs
}

/// The FMI 2.0 `modelDescription.xml`: Model Exchange and Co-Simulation.
pub fn model_description_fmi2<M: Model>() -> String {
    let table = M::VARIABLES;
    let mut xml = String::new();
    let id = M::IDENTIFIER;
    writeln!(xml, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        xml,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{id}\" guid=\"{}\" description=\"{}\" version=\"{VERSION}\" \
         generationTool=\"ftc-fmu {VERSION}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        instantiation_token::<M>(),
        escape(M::DESCRIPTION)
    )
    .unwrap();
    writeln!(
        xml,
        "  <ModelExchange modelIdentifier=\"{id}\" completedIntegratorStepNotNeeded=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"true\"/>"
    )
    .unwrap();
    writeln!(
        xml,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"true\"/>"
    )
    .unwrap();
    units_and_categories(&mut xml, table);
    writeln!(xml, "  <ModelVariables>").unwrap();
    // FMI 2.0 needs no independent variable (and FMI Library refuses one without a start).
    for (vr, var) in table.iter().enumerate().filter(|(_, v)| v.causality != Causality::Independent) {
        let initial = var.initial().map_or(String::new(), |i| format!(" initial=\"{i}\""));
        writeln!(
            xml,
            "    <!-- {} --><ScalarVariable name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}>{}</ScalarVariable>",
            index2(table, vr),
            escape(var.name),
            escape(var.description),
            causality(var),
            var.variability(),
            type_element(table, var)
        )
        .unwrap();
    }
    writeln!(xml, "  </ModelVariables>").unwrap();
    let structure = structure(table);
    writeln!(xml, "  <ModelStructure>").unwrap();
    for (element, unknowns, with_dependencies) in [
        ("Outputs", &structure.outputs, true),
        ("Derivatives", &structure.derivatives, true),
        ("InitialUnknowns", &structure.initial_unknowns, false),
    ] {
        writeln!(xml, "    <{element}>").unwrap();
        for &vr in unknowns {
            // Initial unknowns depend on parameters and inputs: no `dependencies` means all of them.
            let deps = if with_dependencies {
                format!(" dependencies=\"{}\"", dependencies(&table[vr], |vr| index2(table, vr)))
            } else {
                String::new()
            };
            writeln!(xml, "      <Unknown index=\"{}\"{deps}/>", index2(table, vr)).unwrap();
        }
        writeln!(xml, "    </{element}>").unwrap();
    }
    writeln!(xml, "  </ModelStructure>").unwrap();
    writeln!(xml, "</fmiModelDescription>").unwrap();
    xml
}

/// The FMI 3.0 element name of a type.
fn fmi3_type(ty: Type) -> &'static str {
    match ty {
        Type::Real => "Float64",
        Type::Integer => "Int32",
        Type::Boolean => "Boolean",
    }
}

/// The FMI 3.0 `modelDescription.xml`: Model Exchange and Co-Simulation, the same
/// variables and value references as FMI 2.0.
pub fn model_description_fmi3<M: Model>() -> String {
    let table = M::VARIABLES;
    let mut xml = String::new();
    let id = M::IDENTIFIER;
    writeln!(xml, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        xml,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{id}\" instantiationToken=\"{}\" description=\"{}\" version=\"{VERSION}\" \
         generationTool=\"ftc-fmu {VERSION}\" variableNamingConvention=\"flat\">",
        instantiation_token::<M>(),
        escape(M::DESCRIPTION)
    )
    .unwrap();
    writeln!(
        xml,
        "  <ModelExchange modelIdentifier=\"{id}\" needsCompletedIntegratorStep=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" providesAdjointDerivatives=\"false\"/>"
    )
    .unwrap();
    writeln!(
        xml,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" \
         providesDirectionalDerivatives=\"true\" providesAdjointDerivatives=\"false\" hasEventMode=\"false\" \
         providesIntermediateUpdate=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\"/>"
    )
    .unwrap();
    units_and_categories(&mut xml, table);
    writeln!(xml, "  <ModelVariables>").unwrap();
    for (vr, var) in table.iter().enumerate() {
        let initial = var.initial().map_or(String::new(), |i| format!(" initial=\"{i}\""));
        let derivative = var.derivative_of.map_or(String::new(), |of| format!(" derivative=\"{of}\""));
        writeln!(
            xml,
            "    <{ty} name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}{}{derivative}/>",
            escape(var.name),
            escape(var.description),
            causality(var),
            var.variability(),
            value_attributes(var),
            ty = fmi3_type(var.ty),
        )
        .unwrap();
    }
    writeln!(xml, "  </ModelVariables>").unwrap();
    let structure = structure(table);
    writeln!(xml, "  <ModelStructure>").unwrap();
    for &vr in &structure.outputs {
        writeln!(xml, "    <Output valueReference=\"{vr}\" dependencies=\"{}\"/>", dependencies(&table[vr], |vr| vr))
            .unwrap();
    }
    for &vr in &structure.derivatives {
        writeln!(
            xml,
            "    <ContinuousStateDerivative valueReference=\"{vr}\" dependencies=\"{}\"/>",
            dependencies(&table[vr], |vr| vr)
        )
        .unwrap();
    }
    for &vr in &structure.initial_unknowns {
        writeln!(xml, "    <InitialUnknown valueReference=\"{vr}\"/>").unwrap();
    }
    writeln!(xml, "  </ModelStructure>").unwrap();
    writeln!(xml, "</fmiModelDescription>").unwrap();
    xml
}

/// `documentation/index.html`: what the unit does, its variables, the stable steps.
pub fn documentation<M: Model>() -> String {
    let mut rows = String::new();
    for (vr, var) in M::VARIABLES.iter().enumerate() {
        let start = if var.has_start() { value(var, var.start) } else { String::new() };
        let unit = var.unit.map_or(String::new(), |u| u.name().to_string());
        writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{:?}</td><td>{start}</td><td>{unit}</td><td>{}</td></tr>",
            escape(var.name),
            causality(var),
            var.ty,
            escape(var.description)
        )
        .unwrap();
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{id}</title>\
         <style>body{{font-family:sans-serif;max-width:60em;margin:auto}}td,th{{border-bottom:1px solid #ccc;padding:2px 6px;text-align:left}}</style></head>\n\
         <body><h1>{id}</h1><p>{}.</p>{}\n{STABILITY}\n<h2>Variables</h2><p>Angles are in rad (displayed in deg).</p>\
         <table><tr><th>name</th><th>value reference</th><th>causality</th><th>type</th><th>start</th><th>unit</th><th>description</th></tr>\n{rows}</table>\
         <p>Generated by ftc-fmu {VERSION}; instantiation token (GUID) {}. Model Exchange and Co-Simulation; one library per platform \
         (the FMI 2.0 archive's macOS binary holds both architectures), the same numbers on every one. In Model Exchange the paper's fault jumps \
         and reference corners are time events, and a state leaving its projection bounds (eq. 9) is a step event.</p></body></html>\n",
        escape(M::DESCRIPTION),
        M::DOCUMENTATION,
        instantiation_token::<M>(),
        id = M::IDENTIFIER,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftc_fmu::{FtcController, Plant};

    #[test]
    fn tokens_are_distinct_and_shaped_like_uuids() {
        let (p, c) = (instantiation_token::<Plant>(), instantiation_token::<FtcController>());
        assert_ne!(p, c);
        for g in [&p, &c] {
            let groups: Vec<usize> = g.trim_matches(['{', '}']).split('-').map(str::len).collect();
            assert_eq!(groups, [8, 4, 4, 4, 12], "{g}");
        }
        assert_eq!(p, instantiation_token::<Plant>());
    }

    #[test]
    fn one_scalar_variable_per_table_entry() {
        let xml = model_description_fmi2::<FtcController>();
        assert_eq!(xml.matches("<ScalarVariable ").count(), FtcController::VARIABLES.len() - 1, "all but time");
        assert!(xml.contains("<ScalarVariable name=\"ftc\" valueReference=\"51\""));
        assert!(xml.contains("<Boolean start=\"true\"/>"));
        assert!(xml.contains(
            "<Unit name=\"rad\"><BaseUnit rad=\"1\"/><DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/></Unit>"
        ));
        let plant = model_description_fmi2::<Plant>();
        assert!(plant.contains("<Unknown index=\"10\" dependencies=\"\"/>"), "V depends on no input");
    }

    #[test]
    fn derivatives_name_their_states_and_dependencies() {
        let plant = model_description_fmi2::<Plant>();
        // der(V) (index 27) of V (index 10) depends on V, gamma, T, n, sigma_T, sigma_n, w_V, bias_T, bias_n.
        assert!(plant.contains("name=\"der(V)\" valueReference=\"26\""), "{plant}");
        assert!(plant.contains("<Real unit=\"m/s2\" derivative=\"10\"/>"));
        assert!(plant.contains("<Unknown index=\"27\" dependencies=\"10 11 1 2 4 5 7 36 37\"/>"));
        // V_meas (index 42) = V + bias_V (index 39): direct feedthrough of the sensor bias.
        assert!(plant.contains("<Unknown index=\"42\" dependencies=\"10 39\"/>"));
        let fmi3 = model_description_fmi3::<Plant>();
        assert!(
            fmi3.contains("<ContinuousStateDerivative valueReference=\"26\" dependencies=\"9 10 0 1 3 4 6 36 37\"/>"),
            "{fmi3}"
        );
        assert!(fmi3.contains("<Float64 name=\"der(V)\" valueReference=\"26\""));
        assert!(fmi3.contains("derivative=\"9\"/>"));
        assert!(fmi3.contains("<Int32 name=\"scenario\" valueReference=\"25\""));
        assert_eq!(
            fmi3.matches("<InitialUnknown ").count(),
            9,
            "V, gamma, chi, their derivatives and their measurements"
        );
    }
}
