//! The one way the service takes a lock: a thread that panicked while holding one
//! (a caught panic of a campaign, a test) leaves data that is still whole, since every
//! critical section here changes it in one step, so the next holder takes it as it is
//! instead of panicking in turn.

use std::sync::{Mutex, MutexGuard, PoisonError};

/// Locks `mutex`, a poisoned one included.
pub fn lock<T: ?Sized>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}
