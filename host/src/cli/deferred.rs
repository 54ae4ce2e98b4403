//! A [`Terminal`] whose notes (the lines for standard output) are held until the run's
//! summary is printed, so that `simulate` and `calibrate` lead with the summary and their
//! full tables follow it; bars and warnings pass through at once.

use std::sync::Mutex;

use crate::cli::Terminal;
use crate::operations::Progress;

/// The terminal progress with its notes held until [`Deferred::release`].
#[derive(Debug)]
pub struct Deferred {
    terminal: Terminal,
    /// The held notes, each ended by a newline; `None` once released.
    held: Mutex<Option<String>>,
}

impl Deferred {
    /// A terminal that holds its notes.
    #[must_use]
    pub fn new() -> Self {
        Self { terminal: Terminal::new(), held: Mutex::new(Some(String::new())) }
    }

    /// Prints the held notes, and every later note as it comes.
    pub fn release(&self) {
        let held = self.held.lock().map(|mut h| h.take()).unwrap_or_default();
        if let Some(text) = held {
            out!("{text}");
        }
    }
}

impl Default for Deferred {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress for Deferred {
    fn start(&self, label: &str, total: u64) {
        self.terminal.start(label, total);
    }

    fn advance(&self, done: u64, total: u64) {
        self.terminal.advance(done, total);
    }

    fn finish(&self) {
        self.terminal.finish();
    }

    fn note(&self, line: &str) {
        if let Ok(mut held) = self.held.lock()
            && let Some(text) = held.as_mut()
        {
            text.push_str(line);
            text.push('\n');
            return;
        }
        self.terminal.note(line);
    }

    fn warn(&self, line: &str) {
        self.terminal.warn(line);
    }

    fn visible(&self) -> bool {
        self.terminal.visible()
    }
}
