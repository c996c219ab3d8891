//! The one CBOR codec of the service: what the campaign store keeps in its blobs and
//! what the fleet sends over NATS are the same encoding of the same types.

use serde::de::DeserializeOwned;
use serde::Serialize;

pub type EncodeError = ciborium::ser::Error<std::io::Error>;
pub type DecodeError = ciborium::de::Error<std::io::Error>;

/// `value` as CBOR.
pub fn encode(value: &impl Serialize) -> Result<Vec<u8>, EncodeError> {
    let mut bytes = Vec::new();
    ciborium::into_writer(value, &mut bytes)?;
    Ok(bytes)
}

/// The value of the CBOR `bytes`.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, DecodeError> {
    ciborium::from_reader(bytes)
}
