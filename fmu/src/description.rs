//! `modelDescription.xml`, the GUID and `documentation/index.html` of a model,
//! all generated from its variable table.

use std::fmt::Write;

use crate::export::LOG_CATEGORIES;
use crate::model::Model;
use crate::variables::{Causality, Type, Unit, Variable};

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

/// A 64-bit FNV-1a hash of `text`, started from `seed`.
fn fnv1a(text: &str, seed: u64) -> u64 {
    text.bytes().fold(seed, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The GUID: a hash of everything the importer relies on (identifier, version,
/// variable table), so any change of the interface changes it.
pub fn guid<M: Model>() -> String {
    let text = format!("{} {VERSION} {:?}", M::IDENTIFIER, M::VARIABLES);
    let (a, b) = (fnv1a(&text, 0xcbf2_9ce4_8422_2325), fnv1a(&text, 0x8422_2325_cbf2_9ce4));
    format!("{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}", a >> 32, (a >> 16) & 0xffff, a & 0xffff, b >> 48, b & 0xffff_ffff_ffff)
}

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

/// The element `<Real .../>`, `<Integer .../>` or `<Boolean .../>` of a variable.
fn type_element(var: &Variable) -> String {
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
    format!("<{:?}{attrs}/>", var.ty)
}

pub(crate) fn causality(var: &Variable) -> &'static str {
    match var.causality {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

/// `modelDescription.xml` (FMI 2.0 Co-Simulation).
pub fn model_description<M: Model>() -> String {
    let table = M::VARIABLES;
    let mut xml = String::new();
    let id = M::IDENTIFIER;
    writeln!(xml, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        xml,
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{id}\" guid=\"{}\" description=\"{}\" version=\"{VERSION}\" \
         generationTool=\"ftc-fmu {VERSION}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">",
        guid::<M>(),
        escape(M::DESCRIPTION)
    )
    .unwrap();
    writeln!(
        xml,
        "  <CoSimulation modelIdentifier=\"{id}\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
         canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"false\"/>"
    )
    .unwrap();
    writeln!(xml, "  <UnitDefinitions>").unwrap();
    for unit in units_of(table) {
        let base: String = unit.base().iter().map(|(name, exp)| format!(" {name}=\"{exp}\"")).collect();
        let display = unit.display().map_or(String::new(), |(name, factor)| format!("<DisplayUnit name=\"{name}\" factor=\"{factor:?}\"/>"));
        writeln!(xml, "    <Unit name=\"{}\"><BaseUnit{base}/>{display}</Unit>", unit.name()).unwrap();
    }
    writeln!(xml, "  </UnitDefinitions>").unwrap();
    writeln!(xml, "  <LogCategories>").unwrap();
    for (name, description) in LOG_CATEGORIES {
        writeln!(xml, "    <Category name=\"{name}\" description=\"{}\"/>", escape(description)).unwrap();
    }
    writeln!(xml, "  </LogCategories>").unwrap();
    writeln!(xml, "  <DefaultExperiment startTime=\"0.0\" stopTime=\"60.0\" stepSize=\"0.001\"/>").unwrap();
    writeln!(xml, "  <ModelVariables>").unwrap();
    for (vr, var) in table.iter().enumerate() {
        let initial = var.initial().map_or(String::new(), |i| format!(" initial=\"{i}\""));
        writeln!(
            xml,
            "    <!-- {} --><ScalarVariable name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}>{}</ScalarVariable>",
            vr + 1,
            escape(var.name),
            escape(var.description),
            causality(var),
            var.variability(),
            type_element(var)
        )
        .unwrap();
    }
    writeln!(xml, "  </ModelVariables>").unwrap();
    writeln!(xml, "  <ModelStructure>").unwrap();
    let outputs: Vec<(usize, &Variable)> = table.iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).collect();
    writeln!(xml, "    <Outputs>").unwrap();
    for (vr, var) in &outputs {
        let deps: Vec<String> = var
            .depends_on
            .iter()
            .map(|name| (table.iter().position(|v| v.name == *name).expect("dependencies name variables") + 1).to_string())
            .collect();
        writeln!(xml, "      <Unknown index=\"{}\" dependencies=\"{}\"/>", vr + 1, deps.join(" ")).unwrap();
    }
    writeln!(xml, "    </Outputs>").unwrap();
    writeln!(xml, "    <InitialUnknowns>").unwrap();
    for (vr, _) in &outputs {
        writeln!(xml, "      <Unknown index=\"{}\"/>", vr + 1).unwrap();
    }
    writeln!(xml, "    </InitialUnknowns>").unwrap();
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
         <p>Generated by ftc-fmu {VERSION}; GUID {}. FMI 2.0 Co-Simulation, binaries/linux64.</p></body></html>\n",
        escape(M::DESCRIPTION),
        M::DOCUMENTATION,
        guid::<M>(),
        id = M::IDENTIFIER,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FtcController, Plant};

    #[test]
    fn guids_are_distinct_and_shaped_like_uuids() {
        let (p, c) = (guid::<Plant>(), guid::<FtcController>());
        assert_ne!(p, c);
        for g in [&p, &c] {
            let groups: Vec<usize> = g.trim_matches(['{', '}']).split('-').map(str::len).collect();
            assert_eq!(groups, [8, 4, 4, 4, 12], "{g}");
        }
        assert_eq!(p, guid::<Plant>());
    }

    #[test]
    fn one_scalar_variable_per_table_entry() {
        let xml = model_description::<FtcController>();
        assert_eq!(xml.matches("<ScalarVariable ").count(), FtcController::VARIABLES.len());
        assert!(xml.contains("<ScalarVariable name=\"ftc\" valueReference=\"51\""));
        assert!(xml.contains("<Boolean start=\"true\"/>"));
        assert!(xml.contains("<Unit name=\"rad\"><BaseUnit rad=\"1\"/><DisplayUnit name=\"deg\" factor=\"57.29577951308232\"/></Unit>"));
        let plant = model_description::<Plant>();
        assert!(plant.contains("<Unknown index=\"10\" dependencies=\"\"/>"), "V depends on no input");
    }
}
