//! Bounded undo/redo history of material states.
//!
//! Every committed edit pushes the previous state; the oldest entries fall off beyond
//! [`HISTORY_LIMIT`], so thousands of edits keep memory flat. A slider drag is one edit per
//! frame; [`History::commit`] merges edits inside one drag gesture (same `gesture` id) into a
//! single undo step.

use std::collections::VecDeque;

/// Most undo steps kept.
pub const HISTORY_LIMIT: usize = 256;

/// Undo/redo stacks over states of type `T`.
#[derive(Clone, Debug)]
pub struct History<T> {
    undo: VecDeque<T>,
    redo: Vec<T>,
    /// The gesture the newest undo entry belongs to (merging consecutive drags).
    last_gesture: Option<u64>,
}

impl<T> Default for History<T> {
    fn default() -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            last_gesture: None,
        }
    }
}

impl<T: Clone + PartialEq> History<T> {
    /// Records that `before` was replaced. With `gesture = Some(id)` equal to the previous
    /// commit's, the edit merges into that undo step (one drag = one step).
    pub fn commit(&mut self, before: T, gesture: Option<u64>) {
        self.redo.clear();
        if gesture.is_some() && gesture == self.last_gesture && !self.undo.is_empty() {
            return;
        }
        self.last_gesture = gesture;
        self.undo.push_back(before);
        while self.undo.len() > HISTORY_LIMIT {
            self.undo.pop_front();
        }
    }

    /// Steps back: returns the state to restore, taking `current` onto the redo stack.
    pub fn undo(&mut self, current: T) -> Option<T> {
        let prev = self.undo.pop_back()?;
        self.redo.push(current);
        self.last_gesture = None;
        Some(prev)
    }

    /// Steps forward again.
    pub fn redo(&mut self, current: T) -> Option<T> {
        let next = self.redo.pop()?;
        self.undo.push_back(current);
        self.last_gesture = None;
        Some(next)
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Entries held (undo + redo).
    pub fn len(&self) -> usize {
        self.undo.len() + self.redo.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_round_trip_and_redo_cleared_by_a_new_edit() {
        let mut h = History::default();
        h.commit(1, None);
        h.commit(2, None);
        assert_eq!(h.undo(3), Some(2));
        assert_eq!(h.undo(2), Some(1));
        assert_eq!(h.undo(1), None);
        assert_eq!(h.redo(1), Some(2));
        h.commit(2, None);
        assert!(!h.can_redo());
    }

    #[test]
    fn bounded_and_gestures_merge() {
        let mut h = History::default();
        for i in 0..10 * HISTORY_LIMIT {
            h.commit(i, None);
        }
        assert_eq!(h.len(), HISTORY_LIMIT);
        let mut g = History::default();
        g.commit(0, Some(7));
        g.commit(1, Some(7));
        g.commit(2, Some(8));
        assert_eq!(g.undo(3), Some(2));
        assert_eq!(g.undo(2), Some(0));
    }
}
