//! `ClosedLoop.ssp` (SSP 1.0): `SystemStructure.ssd` with the two FMUs as
//! resources, their connectors, the six connections of [`crate::system`], the
//! default experiment, and one `.ssv` parameter set per controller design.
//!
//! Connectors: every output, and the inputs a connection feeds. The other inputs
//! (the LOE factors, disturbances and references) are left out so that they keep
//! their start values: a master that sets every input connector it knows (fmpy
//! does) would otherwise overwrite them. The communication step is in the
//! default experiment's OSP annotation (`osp:FixedStepAlgorithm`), which libcosim
//! reads; SSP 1.0 itself has no step attribute.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

use crate::description::{causality, escape, value};
use crate::system::{self, Component, Design, DESIGNS};
use ftc_fmu::variables::{Causality, Type, Unit, Variable};

const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The MIME types SSP 1.0 names for FMU components and parameter sets.
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
pub const SSV_TYPE: &str = "application/x-ssp-parameter-set";
/// The MIME type of an `.ssp` archive.
pub const SSP_MEDIA_TYPE: &str = "application/x-ssp-package";

const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const OSP_ANNOTATIONS: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// Where a component's FMU lies inside the archive.
pub fn resource(component: &Component) -> String {
    format!("resources/{}", component.fmu_file())
}

/// Where a design's parameter set lies inside the archive.
pub fn ssv_resource(design: &Design) -> String {
    format!("resources/{}.ssv", design.name)
}

/// The variables of a component that are connectors, in value-reference order.
pub fn connectors(component: &Component) -> Vec<&'static Variable> {
    component
        .variables
        .iter()
        .filter(|v| match v.causality {
            Causality::Output => true,
            Causality::Input => system::is_connected(component, v),
            Causality::Parameter | Causality::Local | Causality::Independent => false,
        })
        .collect()
}

fn type_element(var: &Variable) -> String {
    match (var.ty, var.unit) {
        (Type::Real, Some(unit)) => format!("<ssc:Real unit=\"{}\"/>", unit.name()),
        (ty, _) => format!("<ssc:{ty:?}/>"),
    }
}

/// `SystemStructure.ssd`.
pub fn system_structure() -> String {
    let mut xml = String::new();
    let w = &mut xml;
    writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        w,
        "<ssd:SystemStructureDescription xmlns:ssc=\"{SSC}\" xmlns:ssd=\"{SSD}\" xmlns:osp=\"{OSP_ANNOTATIONS}\" version=\"1.0\" name=\"{}\" \
         generationTool=\"ftc-fmu {VERSION}\">",
        system::NAME
    )
    .unwrap();
    writeln!(
        w,
        "  <ssd:System name=\"{}\" description=\"The fault-tolerant closed loop of Zhou &amp; Xu (2015): UavPlant and FtcController, \
         the paper's Section 4 scenario built in (scenario = 1)\">",
        system::NAME
    )
    .unwrap();
    writeln!(w, "    <ssd:Elements>").unwrap();
    for component in system::components() {
        writeln!(
            w,
            "      <ssd:Component name=\"{}\" type=\"{FMU_TYPE}\" source=\"{}\">",
            component.name,
            resource(&component)
        )
        .unwrap();
        writeln!(w, "        <ssd:Connectors>").unwrap();
        for var in connectors(&component) {
            writeln!(
                w,
                "          <ssd:Connector name=\"{}\" kind=\"{}\">{}</ssd:Connector>",
                escape(var.name),
                causality(var),
                type_element(var)
            )
            .unwrap();
        }
        writeln!(w, "        </ssd:Connectors>").unwrap();
        if component == Design::component() {
            writeln!(w, "        <ssd:ParameterBindings>").unwrap();
            writeln!(
                w,
                "          <ssd:ParameterBinding type=\"{SSV_TYPE}\" source=\"{}\"/>",
                ssv_resource(&DESIGNS[0])
            )
            .unwrap();
            writeln!(w, "        </ssd:ParameterBindings>").unwrap();
        }
        writeln!(w, "      </ssd:Component>").unwrap();
    }
    writeln!(w, "    </ssd:Elements>").unwrap();
    writeln!(w, "    <ssd:Connections>").unwrap();
    for c in system::connections() {
        let name = escape(c.variable.name);
        writeln!(
            w,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{name}\" endElement=\"{}\" endConnector=\"{name}\"/>",
            c.from.name, c.to.name
        )
        .unwrap();
    }
    writeln!(w, "    </ssd:Connections>").unwrap();
    writeln!(w, "  </ssd:System>").unwrap();
    writeln!(w, "  <ssd:Units>").unwrap();
    for unit in units() {
        let base: String = unit.base().iter().map(|(name, exp)| format!(" {name}=\"{exp}\"")).collect();
        writeln!(w, "    <ssc:Unit name=\"{}\"><ssc:BaseUnit{base}/></ssc:Unit>", unit.name()).unwrap();
    }
    writeln!(w, "  </ssd:Units>").unwrap();
    writeln!(
        w,
        "  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\">",
        system::START_TIME,
        system::STOP_TIME
    )
    .unwrap();
    writeln!(
        w,
        "    <ssd:Annotations><ssc:Annotation type=\"com.opensimulationplatform\"><osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{:?}\"/>\
         </osp:Algorithm></ssc:Annotation></ssd:Annotations>",
        system::STEP_SIZE
    )
    .unwrap();
    writeln!(w, "  </ssd:DefaultExperiment>").unwrap();
    writeln!(w, "</ssd:SystemStructureDescription>").unwrap();
    xml
}

/// The units of every connector.
fn units() -> Vec<Unit> {
    let used: Vec<Unit> = system::components().iter().flat_map(connectors).filter_map(|v| v.unit).collect();
    Unit::ALL.into_iter().filter(|u| used.contains(u)).collect()
}

/// The `.ssv` of a design: every controller parameter, names as in its modelDescription.
pub fn parameter_set(design: &Design) -> Result<String, String> {
    let mut xml = String::new();
    let w = &mut xml;
    writeln!(w, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>").unwrap();
    writeln!(
        w,
        "<ssv:ParameterSet xmlns:ssv=\"{SSV}\" version=\"1.0\" name=\"{}\" description=\"{}\" generationTool=\"ftc-fmu {VERSION}\">",
        design.name,
        escape(design.description)
    )
    .unwrap();
    writeln!(w, "  <ssv:Parameters>").unwrap();
    for (var, v) in design.parameters()? {
        writeln!(
            w,
            "    <ssv:Parameter name=\"{}\"><ssv:{:?} value=\"{}\"/></ssv:Parameter>",
            escape(var.name),
            var.ty,
            value(var, v)
        )
        .unwrap();
    }
    writeln!(w, "  </ssv:Parameters>").unwrap();
    writeln!(w, "</ssv:ParameterSet>").unwrap();
    Ok(xml)
}

/// Writes `<dir>/ClosedLoop.ssp` around the FMUs already written into `dir`.
pub fn write_ssp(dir: &Path) -> io::Result<PathBuf> {
    let path = dir.join(format!("{}.ssp", system::NAME));
    let mut entries: Vec<(String, Vec<u8>)> = vec![("SystemStructure.ssd".into(), system_structure().into_bytes())];
    for component in system::components() {
        entries.push((resource(&component), std::fs::read(dir.join(component.fmu_file()))?));
    }
    for design in &DESIGNS {
        entries.push((ssv_resource(design), parameter_set(design).map_err(io::Error::other)?.into_bytes()));
    }
    let mut zip = ZipWriter::new(File::create(&path)?);
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated).unix_permissions(0o644);
    for (name, data) in entries {
        zip.start_file(name, options).map_err(io::Error::other)?;
        zip.write_all(&data)?;
    }
    zip.finish().map_err(io::Error::other)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn connectors_are_outputs_and_fed_inputs() {
        let [plant, controller] = system::components();
        let names = |c: &Component| connectors(c).iter().map(|v| v.name).collect::<Vec<_>>();
        assert_eq!(names(&plant), ["T", "n", "mu", "V", "gamma", "chi", "V_meas", "gamma_meas", "chi_meas"]);
        assert_eq!(&names(&controller)[..4], ["V", "gamma", "chi", "T"]);
        assert_eq!(
            names(&controller).len(),
            3 + 19,
            "the measurement, the 13 outputs, the 3 fault flags and the 3 governed commands"
        );
    }

    #[test]
    fn the_ssd_binds_the_paper_design_and_wires_six_connections() {
        let ssd = system_structure();
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 6);
        assert!(ssd.contains("<ssd:Connection startElement=\"controller\" startConnector=\"mu\" endElement=\"plant\" endConnector=\"mu\"/>"));
        assert!(ssd.contains(
            "<ssd:ParameterBinding type=\"application/x-ssp-parameter-set\" source=\"resources/paper.ssv\"/>"
        ));
        assert!(ssd.contains("<ssd:Connector name=\"chi\" kind=\"output\"><ssc:Real unit=\"rad\"/></ssd:Connector>"));
        assert!(ssd.contains("<ssc:Unit name=\"N\"><ssc:BaseUnit kg=\"1\" m=\"1\" s=\"-2\"/></ssc:Unit>"));
        assert!(ssd.contains("<osp:FixedStepAlgorithm baseStepSize=\"0.001\"/>"));
        let doc =
            roxmltree::Document::parse(&ssd).expect("well-formed (tests/fmu validates it against the SSP 1.0 XSDs)");
        let connectors = doc.descendants().filter(|n| n.has_tag_name((SSD, "Connector"))).count();
        assert_eq!(connectors, 9 + 3 + 19);
    }

    #[test]
    fn the_bounded_set_differs_from_the_paper_in_m_max_only() {
        let paper = parameter_set(&DESIGNS[0]).unwrap();
        let bounded = parameter_set(&DESIGNS[1]).unwrap();
        assert!(paper.contains("<ssv:Parameter name=\"m_max\"><ssv:Real value=\"0.0\"/></ssv:Parameter>"));
        assert!(bounded.contains("<ssv:Parameter name=\"m_max\"><ssv:Real value=\"0.3\"/></ssv:Parameter>"));
        assert!(paper.contains("<ssv:Parameter name=\"ftc\"><ssv:Boolean value=\"true\"/></ssv:Parameter>"));
        assert!(paper.contains("<ssv:Parameter name=\"scenario\"><ssv:Integer value=\"1\"/></ssv:Parameter>"));
        let differing: Vec<(&str, &str)> = paper.lines().zip(bounded.lines()).filter(|(a, b)| a != b).collect();
        assert_eq!(differing.len(), 2, "the header and m_max: {differing:?}");
        let doc = roxmltree::Document::parse(&bounded).unwrap();
        assert_eq!(doc.root_element().attribute("name"), Some("sampled-bounded"));
    }
}
