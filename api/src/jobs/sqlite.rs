//! What the embedded (SQLite) job stores share: a file opened with write-ahead logging,
//! documents as CBOR columns (every double comes back bit for bit), counts as integers.

use std::path::Path;

use rusqlite::Connection;

use super::store::StoreError;

impl From<rusqlite::Error> for StoreError {
    fn from(e: rusqlite::Error) -> Self {
        Self::backend(e)
    }
}

/// Opens (or creates) `file` with WAL journaling and `synchronous = NORMAL` (a write is
/// durable once it returns, whatever happens to the process afterwards); `prepare` then
/// checks or upgrades it.
pub fn open(
    file: &Path,
    prepare: impl FnOnce(&mut Connection) -> rusqlite::Result<()>,
) -> rusqlite::Result<Connection> {
    let mut db = Connection::open(file)?;
    db.busy_timeout(std::time::Duration::from_secs(5))?;
    db.pragma_update(None, "journal_mode", "WAL")?;
    db.pragma_update(None, "synchronous", "NORMAL")?;
    db.pragma_update(None, "foreign_keys", "ON")?;
    prepare(&mut db)?;
    Ok(db)
}

/// The count in `column` of `row`.
pub fn count(row: &rusqlite::Row<'_>, column: usize) -> rusqlite::Result<usize> {
    Ok(super::store::count(row.get(column)?))
}

/// `value` as CBOR.
pub fn encode(value: &impl serde::Serialize) -> rusqlite::Result<Vec<u8>> {
    crate::cbor::encode(value).map_err(|e| rusqlite::Error::ToSqlConversionFailure(Box::new(e)))
}

/// The value of the CBOR in `column`.
pub fn decode<T: serde::de::DeserializeOwned>(row: &rusqlite::Row<'_>, column: usize) -> rusqlite::Result<T> {
    let bytes: Vec<u8> = row.get(column)?;
    crate::cbor::decode(&bytes)
        .map_err(|e| rusqlite::Error::FromSqlConversionFailure(column, rusqlite::types::Type::Blob, Box::new(e)))
}

/// The optional CBOR value in `column` (null: none).
pub fn decode_optional<T: serde::de::DeserializeOwned>(
    row: &rusqlite::Row<'_>,
    column: usize,
) -> rusqlite::Result<Option<T>> {
    match row.get_ref(column)? {
        rusqlite::types::ValueRef::Null => Ok(None),
        _ => decode(row, column).map(Some),
    }
}

/// Whether `e` says a stored value does not decode (the job holding it is damaged).
pub fn is_damage(e: &rusqlite::Error) -> bool {
    matches!(e, rusqlite::Error::FromSqlConversionFailure(..) | rusqlite::Error::InvalidColumnType(..))
}
