//! FMU state snapshots: taking and restoring them, and their serialized form.

use std::any::Any;

use super::{Failure, Instance, Outcome, State, Status};
use crate::model::{instantiation_token, Model};

/// Identifies the serialized format; bump [`FORMAT_VERSION`] when the header changes.
const MAGIC: &[u8; 8] = b"ftc-fmu\0";
const FORMAT_VERSION: u32 = 2;
/// Bytes of the instantiation token (`{8-4-4-4-12}`).
const TOKEN_LEN: usize = 38;
/// magic, token, then 7 words (format, model layout, interface, table length,
/// state, flags, last step status) and the start time.
const HEADER: usize = 8 + TOKEN_LEN + 4 * 7 + 8;

impl<M: Model> Instance<M> {
    pub(super) fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.serialized_size());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(instantiation_token::<M>().as_bytes());
        let flags = u32::from(self.model.is_some())
            | u32::from(self.terminated) << 1
            | u32::from(self.outputs_current) << 2
            | u32::from(self.derivatives_current) << 3;
        let words = [
            FORMAT_VERSION,
            M::LAYOUT_VERSION,
            self.interface as u32,
            self.values.len() as u32,
            self.state as u32,
            flags,
            self.last_step as u32,
        ];
        for word in words {
            out.extend_from_slice(&word.to_le_bytes());
        }
        out.extend_from_slice(&self.start_time.to_le_bytes());
        let model_state = self.model.as_ref().map_or_else(|| vec![0.0; M::STATE_LEN], M::save);
        for v in self.values.iter().chain(&model_state) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    pub(super) fn decode(&self, bytes: &[u8]) -> Result<Self, String> {
        let size = HEADER + 8 * (M::VARIABLES.len() + M::STATE_LEN);
        if bytes.len() < 8 + TOKEN_LEN || &bytes[..8] != MAGIC {
            return Err("not a serialized ftc-fmu state".into());
        }
        let token = instantiation_token::<M>();
        if &bytes[8..8 + TOKEN_LEN] != token.as_bytes() {
            let given = String::from_utf8_lossy(&bytes[8..8 + TOKEN_LEN]);
            return Err(format!(
                "the serialized state belongs to instantiation token {given}, not {} {token}",
                M::IDENTIFIER
            ));
        }
        if bytes.len() != size {
            return Err(format!("a serialized {} state has {size} bytes, got {}", M::IDENTIFIER, bytes.len()));
        }
        let word = |i: usize| {
            u32::from_le_bytes(bytes[8 + TOKEN_LEN + 4 * i..12 + TOKEN_LEN + 4 * i].try_into().expect("4 bytes"))
        };
        let real = |offset: usize| f64::from_le_bytes(bytes[offset..offset + 8].try_into().expect("8 bytes"));
        if word(0) != FORMAT_VERSION {
            return Err(format!("serialized state format {} is not the supported {FORMAT_VERSION}", word(0)));
        }
        if word(1) != M::LAYOUT_VERSION {
            return Err(format!(
                "serialized {} state layout {} is not the supported {}",
                M::IDENTIFIER,
                word(1),
                M::LAYOUT_VERSION
            ));
        }
        if word(2) != self.interface as u32 {
            return Err(format!("the serialized state was taken from another interface than {:?}", self.interface));
        }
        if word(3) as usize != M::VARIABLES.len() {
            return Err(format!(
                "serialized state has {} variables, {} has {}",
                word(3),
                M::IDENTIFIER,
                M::VARIABLES.len()
            ));
        }
        let state = State::from_code(word(4)).ok_or("serialized state has an unknown instance state")?;
        let flags = word(5);
        let last_step =
            [Status::Ok, Status::Discard].into_iter().find(|s| *s as u32 == word(6)).ok_or("unknown step status")?;
        let start_time = real(HEADER - 8);
        let reals: Vec<f64> = (0..M::VARIABLES.len() + M::STATE_LEN).map(|i| real(HEADER + 8 * i)).collect();
        let (values, model_state) = reals.split_at(M::VARIABLES.len());
        let model = if flags & 1 != 0 {
            let mut model = M::build(values, start_time)?;
            model.restore(model_state);
            Some(model)
        } else if matches!(state, State::Instantiated | State::InitializationMode) {
            None
        } else {
            return Err(format!("serialized state in {state:?} has no model state"));
        };
        Ok(Instance {
            interface: self.interface,
            values: values.to_vec(),
            model,
            state,
            start_time,
            outputs_current: flags & 4 != 0,
            derivatives_current: flags & 8 != 0,
            terminated: flags & 2 != 0,
            last_step,
            tables: self.tables.clone(),
        })
    }

    pub(super) fn saved<'a>(&self, snapshot: &'a dyn Any) -> Outcome<&'a Instance<M>> {
        snapshot.downcast_ref::<Instance<M>>().filter(|saved| saved.interface == self.interface).ok_or_else(|| {
            Failure::usage(format!(
                "the FMU state was not taken from a {} {:?} instance",
                M::IDENTIFIER,
                self.interface
            ))
        })
    }

    pub(super) fn snapshot(&self) -> Box<dyn Any> {
        Box::new(self.clone())
    }

    pub(super) fn restore(&mut self, snapshot: &dyn Any) -> Outcome {
        *self = self.saved(snapshot)?.clone();
        Ok(())
    }

    pub(super) fn serialized_size(&self) -> usize {
        HEADER + 8 * (self.values.len() + M::STATE_LEN)
    }

    pub(super) fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>> {
        self.saved(snapshot).map(Instance::encode)
    }

    pub(super) fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>> {
        self.decode(bytes).map(|i| Box::new(i) as Box<dyn Any>).map_err(Failure::usage)
    }
}
