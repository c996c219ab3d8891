//! The FMUs' variable names pinned byte for byte: both model descriptions (FMI 2.0 and
//! 3.0) of both FMUs, against `tests/fixtures/channels/` written before the channels
//! became a type (`ftc::channels`). `FTC_WRITE_FIXTURES=1` writes the files instead of
//! comparing (only when the bytes are meant to move, e.g. a new variable).

use std::path::Path;

use ftc_fmu::controller::FtcController;
use ftc_fmu::plant::Plant;
use ftc_fmu_packager::description::{model_description_fmi2, model_description_fmi3};

fn pinned(name: &str, xml: String) {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/channels").join(name);
    if std::env::var_os("FTC_WRITE_FIXTURES").is_some() {
        std::fs::write(&fixture, &xml).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&fixture).unwrap();
    if xml != expected {
        let line = xml.lines().zip(expected.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "{name} moved at line {}:\n  now:     {}\n  fixture: {}",
            line + 1,
            xml.lines().nth(line).unwrap_or(""),
            expected.lines().nth(line).unwrap_or("")
        );
    }
}

#[test]
fn both_model_descriptions_of_both_fmus_keep_their_bytes() {
    pinned("FtcController.fmi2.xml", model_description_fmi2::<FtcController>());
    pinned("FtcController.fmi3.xml", model_description_fmi3::<FtcController>());
    pinned("UavPlant.fmi2.xml", model_description_fmi2::<Plant>());
    pinned("UavPlant.fmi3.xml", model_description_fmi3::<Plant>());
}
