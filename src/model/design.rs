//! The two designs of the auxiliary system and the reconfigurable controller: the
//! paper's (Section 4) and a robust one beside it that keeps the paper's structure and
//! adds what a flight-control engineer adds to a published law.

use crate::gains::Gains;

/// Which design yields the gains and limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Design {
    /// Section 4 of the paper: unbounded sliding gain, unlimited command.
    #[default]
    Paper,
    /// The paper's law with a bounded sliding gain (`m_max`), command limits with
    /// anti-windup, estimation from the delivered command, and gains that hold in the
    /// sampled loop.
    Robust,
}

impl Design {
    /// Both designs in the order of the controller FMU's `design` parameter (0, 1).
    pub const ALL: [Design; 2] = [Design::Paper, Design::Robust];

    /// The design numbered `index` by the controller FMU's `design` parameter.
    pub fn from_index(index: i64) -> Option<Self> {
        usize::try_from(index).ok().and_then(|i| Self::ALL.get(i).copied())
    }

    /// The gains (and the switch for the command limits) of the design.
    pub fn gains(self) -> Gains {
        let paper = Gains::default();
        match self {
            Design::Paper => paper,
            Design::Robust => Gains {
                gamma1: 16.0,
                a: [-20.0, -2.0, -2.0],
                p: [0.00625, 180.0, 200.0],
                m_max: Some(0.3),
                command_limits: true,
                predict_measurement: true,
                filtered_regressor: true,
                ..paper
            },
        }
    }
}
