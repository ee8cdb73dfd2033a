//! Watching a generation as it runs, and stopping it: [`Control`].

use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};

use serde::Serialize;

/// What a generation is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Stage {
    /// Not started: enumerating part groups and crossovers.
    Planning,
    /// Making the crossovers and filtering them (`total` is the number to make).
    Crossovers,
    /// Scoring the offspring diversity selection kept (`total` is their number).
    Scoring,
    /// Finished, or stopped by [`Control::cancel`].
    Done,
}

impl Stage {
    fn from_u8(v: u8) -> Stage {
        match v {
            1 => Stage::Crossovers,
            2 => Stage::Scoring,
            3 => Stage::Done,
            _ => Stage::Planning,
        }
    }
}

/// A snapshot of a generation's progress ([`Control::progress`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Progress {
    /// The stage.
    pub stage: Stage,
    /// Items of the stage done (crossovers made, offspring scored).
    pub done: usize,
    /// Items of the stage in all.
    pub total: usize,
    /// Whether [`Control::cancel`] was called.
    pub cancelled: bool,
}

/// Shared between a running generation ([`crate::evolve_compact_with`],
/// [`crate::run::Run::step_with`]) and whoever watches it, from any thread: the generation
/// reports its progress here, and checks for cancellation between crossovers and between
/// offspring scores. A cancelled generation stops with [`crate::EvolveError::Cancelled`]
/// and leaves a run as it was.
///
/// Cancellation only ever turns a generation into that error, so a generation that
/// completes is the same whether or not anyone watched it.
///
/// ```
/// use fame_evolve::{Control, Stage};
///
/// let control = Control::new();
/// assert_eq!(control.progress().stage, Stage::Planning);
/// control.cancel();
/// assert!(control.is_cancelled());
/// ```
#[derive(Debug, Default)]
pub struct Control {
    cancelled: AtomicBool,
    stage: AtomicU8,
    done: AtomicUsize,
    total: AtomicUsize,
}

impl Control {
    /// A control nobody has cancelled, at [`Stage::Planning`].
    pub fn new() -> Self {
        Control::default()
    }

    /// Asks the generation to stop at its next check (between crossovers or scores).
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::SeqCst);
    }

    /// Whether [`Self::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::SeqCst)
    }

    /// Where the generation is.
    pub fn progress(&self) -> Progress {
        // The stage is read last, so a snapshot never pairs a new stage with the old
        // counts' total (counts are reset before the stage moves on).
        let done = self.done.load(Ordering::SeqCst);
        let total = self.total.load(Ordering::SeqCst);
        Progress {
            stage: Stage::from_u8(self.stage.load(Ordering::SeqCst)),
            done: done.min(total),
            total,
            cancelled: self.is_cancelled(),
        }
    }

    /// Enters `stage` with `total` items to do.
    pub(crate) fn enter(&self, stage: Stage, total: usize) {
        self.done.store(0, Ordering::SeqCst);
        self.total.store(total, Ordering::SeqCst);
        self.stage.store(stage as u8, Ordering::SeqCst);
    }

    /// One more item of the stage done.
    pub(crate) fn tick(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}
