//! `target/fmu/osp/`: the closed loop of [`crate::system`] as an OSP-IS system
//! structure (`OspSystemStructure.xml`, read by libcosim and cosim-cli) with the
//! two FMUs beside it: fixed-step algorithm, base step 1 ms, the controller's
//! parameters of a design as initial values, the six connections as
//! `VariableConnection`s. Plain variable connections need no OSP model
//! descriptions (libcosim reads those only for variable groups).
//!
//! `OspSystemStructure.xml` carries the default design ([`DESIGNS`]`[0]`); every
//! other design gets `OspSystemStructure_<design>.xml` beside it.

use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use crate::description::{escape, value};
use crate::system::{self, Design, DESIGNS};

const OSP: &str = "http://opensimulationplatform.com/MSMI/OSPSystemStructure";

/// The file name of a design's system structure.
pub fn file_name(design: &Design) -> String {
    if *design == DESIGNS[0] {
        "OspSystemStructure.xml".into()
    } else {
        format!("OspSystemStructure_{}.xml", design.name)
    }
}

/// `OspSystemStructure.xml` with the controller set to `design`.
pub fn system_structure(design: &Design) -> Result<String, String> {
    let parameters = design.parameters()?;
    let mut xml = String::new();
    let w = &mut xml;
    writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(w, "<!-- {}: {} -->", system::NAME, escape(design.description).replace("--", "-")).unwrap();
    writeln!(w, "<OspSystemStructure xmlns=\"{OSP}\" version=\"0.1\">").unwrap();
    writeln!(w, "  <StartTime>{:?}</StartTime>", system::START_TIME).unwrap();
    writeln!(w, "  <EndTime>{:?}</EndTime>", system::STOP_TIME).unwrap();
    writeln!(w, "  <BaseStepSize>{:?}</BaseStepSize>", system::STEP_SIZE).unwrap();
    writeln!(w, "  <Algorithm>fixedStep</Algorithm>").unwrap();
    writeln!(w, "  <Simulators>").unwrap();
    for component in system::components() {
        if component != Design::component() {
            writeln!(w, "    <Simulator name=\"{}\" source=\"{}\"/>", component.name, component.fmu_file()).unwrap();
            continue;
        }
        writeln!(w, "    <Simulator name=\"{}\" source=\"{}\">", component.name, component.fmu_file()).unwrap();
        writeln!(w, "      <InitialValues>").unwrap();
        for (var, v) in &parameters {
            writeln!(
                w,
                "        <InitialValue variable=\"{}\"><{:?} value=\"{}\"/></InitialValue>",
                escape(var.name),
                var.ty,
                value(var, *v)
            )
            .unwrap();
        }
        writeln!(w, "      </InitialValues>").unwrap();
        writeln!(w, "    </Simulator>").unwrap();
    }
    writeln!(w, "  </Simulators>").unwrap();
    writeln!(w, "  <Connections>").unwrap();
    for c in system::connections() {
        let name = escape(c.variable.name);
        writeln!(
            w,
            "    <VariableConnection><Variable simulator=\"{}\" name=\"{name}\" causality=\"output\"/>\
             <Variable simulator=\"{}\" name=\"{name}\" causality=\"input\"/></VariableConnection>",
            c.from.name, c.to.name
        )
        .unwrap();
    }
    writeln!(w, "  </Connections>").unwrap();
    writeln!(w, "</OspSystemStructure>").unwrap();
    Ok(xml)
}

/// Writes `<fmu_dir>/osp/` (one system structure per design, both FMUs copied beside them).
pub fn write_osp(fmu_dir: &Path) -> io::Result<Vec<PathBuf>> {
    let dir = fmu_dir.join("osp");
    std::fs::create_dir_all(&dir)?;
    for component in system::components() {
        std::fs::copy(fmu_dir.join(component.fmu_file()), dir.join(component.fmu_file()))?;
    }
    DESIGNS
        .iter()
        .map(|design| {
            let path = dir.join(file_name(design));
            std::fs::write(&path, system_structure(design).map_err(io::Error::other)?)?;
            Ok(path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_structure_per_design_with_its_initial_values() {
        assert_eq!(file_name(&DESIGNS[0]), "OspSystemStructure.xml");
        assert_eq!(file_name(&DESIGNS[1]), "OspSystemStructure_sampled-bounded.xml");
        let bounded = system_structure(&DESIGNS[1]).unwrap();
        let doc = roxmltree::Document::parse(&bounded).unwrap();
        let m_max = doc.descendants().find(|n| n.attribute("variable") == Some("m_max")).unwrap();
        assert_eq!(m_max.first_element_child().unwrap().attribute("value"), Some("0.3"));
        let connections: Vec<_> = doc.descendants().filter(|n| n.has_tag_name((OSP, "VariableConnection"))).collect();
        assert_eq!(connections.len(), 6);
        let first: Vec<_> =
            connections[0].children().filter(|n| n.is_element()).map(|n| n.attribute("simulator").unwrap()).collect();
        assert_eq!(first, ["plant", "controller"]);
        assert!(bounded.contains("<BaseStepSize>0.001</BaseStepSize>"));
    }
}
