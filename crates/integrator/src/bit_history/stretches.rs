//! The monotone stretches of the bit's angle history, for a delay search in
//! O(stretches + log samples) instead of a scan of every sample.
//!
//! A stretch is a maximal run of sampling intervals whose angle changes all
//! have one sign (flat intervals, a stuck bit, join any): over it φ_b is
//! monotone (not strictly), so whether it brackets a target angle is read
//! off its two ends, and the newest interval in it that does is found by
//! bisection. Searching the stretches newest first gives exactly the
//! interval the linear scan from the newest sample back finds (the newest
//! whose ends bracket the target, flat intervals skipped): a stretch whose
//! end values bracket the target holds such an interval (φ_b monotone and
//! continuous over it), one that does not holds none.
//!
//! Samples are counted from the history's first ever (absolute indices),
//! so dropping the oldest samples moves no stretch.

use std::collections::VecDeque;

/// The stretches of the finished intervals (every interval but the newest,
/// whose end the scheme still corrects).
#[derive(Debug, Clone, Default)]
pub(super) struct Stretches {
    /// (absolute index of the stretch's first sample, direction: +1 rising,
    /// −1 falling, 0 flat so far), oldest first.
    starts: VecDeque<(u64, i8)>,
}

/// The sign of an angle change.
fn direction(from: f64, to: f64) -> i8 {
    if to > from {
        1
    } else if to < from {
        -1
    } else {
        0
    }
}

impl Stretches {
    /// Forgets every stretch.
    pub(super) fn clear(&mut self) {
        self.starts.clear();
    }

    /// Adds the finished interval from absolute sample `index` to
    /// `index + 1`, angles `from` → `to`.
    pub(super) fn finish(&mut self, index: u64, from: f64, to: f64) {
        let dir = direction(from, to);
        match self.starts.back_mut() {
            None => self.starts.push_back((index, dir)),
            Some((_, last)) if *last == 0 => *last = dir,
            Some((_, last)) if dir != 0 && dir != *last => self.starts.push_back((index, dir)),
            Some(_) => {}
        }
    }

    /// Drops the stretches wholly before absolute sample `first` (the
    /// oldest kept).
    pub(super) fn drop_before(&mut self, first: u64) {
        while self.starts.len() > 1 && self.starts[1].0 <= first {
            self.starts.pop_front();
        }
    }

    /// The newest finished interval (its first sample's position in the
    /// kept samples) whose ends bracket `target` with distinct angles, or
    /// `None`. `angle(k)` is the angle of kept sample k, `first` the
    /// absolute index of kept sample 0, `last` the position of the newest
    /// finished interval's end.
    pub(super) fn find(&self, target: f64, first: u64, last: usize, angle: &dyn Fn(usize) -> f64) -> Option<usize> {
        let mut end = last;
        for &(start, dir) in self.starts.iter().rev() {
            let begin = start.saturating_sub(first) as usize;
            if begin >= end {
                continue;
            }
            let (a, b) = (angle(begin), angle(end));
            let (low, high) = (a.min(b), a.max(b));
            if dir != 0 && low < high && (low..=high).contains(&target) {
                return Some(newest_bracket(begin, end, dir, target, angle));
            }
            end = begin;
        }
        None
    }
}

/// In samples `begin..=end` monotone in direction `dir` (±1) whose ends
/// bracket `target`, the newest interval k (samples k, k + 1) with
/// distinct ends bracketing it: bisection for the first sample past the
/// target (module doc; a target equal to the stretch's far end takes the
/// last interval reaching it).
fn newest_bracket(begin: usize, end: usize, dir: i8, target: f64, angle: &dyn Fn(usize) -> f64) -> usize {
    // φ oriented rising.
    let rising = |k: usize| if dir > 0 { angle(k) } else { -angle(k) };
    let target = if dir > 0 { target } else { -target };
    // The first index in begin..=end+1 where `past` holds (`past` monotone).
    let first_where = |past: &dyn Fn(f64) -> bool| {
        let (mut lo, mut hi) = (begin, end + 1);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if past(rising(mid)) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        lo
    };
    let beyond = first_where(&|v| v > target);
    if beyond <= end {
        return beyond - 1;
    }
    // The target is the stretch's largest value: the interval rising into it.
    first_where(&|v| v >= target) - 1
}
