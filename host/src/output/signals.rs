//! SIGINT and SIGTERM while a command writes its outputs: once [`watch`] is called, a signal
//! no longer ends the process at once but is recorded, and the command, which asks
//! [`caught`] where it waits (the PDF printer's run) and before it renames its outputs into
//! place, stops the browser, removes its partial files and ends with status 128 + the
//! signal's number, its earlier outputs untouched (docs/OUTPUT.md).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

/// The signal caught since [`watch`] (0: none).
static CAUGHT: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// From now on, SIGINT and SIGTERM are recorded for [`caught`] instead of ending the
/// process. Called again, it does nothing.
///
/// # Errors
/// The handler could not be installed.
pub fn watch() -> std::io::Result<()> {
    if CAUGHT.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(AtomicUsize::new(0));
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(&flag), signal as usize)?;
    }
    let _ = CAUGHT.set(flag);
    Ok(())
}

/// The signal caught since [`watch`], if any.
#[must_use]
pub fn caught() -> Option<i32> {
    let signal = CAUGHT.get()?.load(Ordering::SeqCst);
    (signal != 0).then(|| i32::try_from(signal).unwrap_or(SIGTERM))
}

/// The name of `signal`, as the messages give it.
#[must_use]
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
