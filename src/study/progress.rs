//! Progress of a long study, reported to whoever runs it: the studies stay silent, the command line draws a bar
//! on a terminal, tests and bindings pass [`Silent`].

/// A receiver of progress: a stage of `total` steps begins, steps are done, the stage ends. Called from worker
/// threads, hence `Sync`.
pub trait Progress: Sync {
    /// A stage named `what` of `total` steps begins.
    fn begin(&self, what: &str, total: u64) {
        let _ = (what, total);
    }
    /// The step now under way is `what` (a label for the stage's display).
    fn note(&self, what: &str) {
        let _ = what;
    }
    /// `steps` more steps are done.
    fn advance(&self, steps: u64) {
        let _ = steps;
    }
    /// The stage ends.
    fn end(&self) {}
}

/// No progress shown.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {}
