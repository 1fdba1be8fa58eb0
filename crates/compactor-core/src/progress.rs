//! [`Progress`]: what a long job (a map, a sweep, a fit) tells while it runs, for a progress
//! bar or a journal. As argmin's observers: one parameter, `()` for "tell nothing", any
//! `Fn(&E) + Sync` closure for something.

/// Told of each event `E` of a long job as it happens, from any worker thread.
///
/// ```
/// use compactor_core::Progress;
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// fn job(progress: impl Progress<usize>) {
///     (0..3).for_each(|i| progress.tell(&i));
/// }
/// job(()); // nothing told
/// let seen = AtomicUsize::new(0);
/// job(|_: &usize| {
///     seen.fetch_add(1, Ordering::Relaxed);
/// });
/// assert_eq!(seen.into_inner(), 3);
/// ```
pub trait Progress<E>: Sync {
    /// One event happened.
    fn tell(&self, event: &E);
}

/// Tells nothing.
impl<E> Progress<E> for () {
    fn tell(&self, _: &E) {}
}

impl<E, F: Fn(&E) + Sync> Progress<E> for F {
    fn tell(&self, event: &E) {
        self(event)
    }
}
