//! Resource limits shared by every stage: a wall-clock deadline and a
//! memory budget. A stage polls [`exceeded`] in its loops and stops with an
//! answer of UNKNOWN naming the limit, never with an abort.
//!
//! Memory is a process resource, so its budget is process-wide: the binary
//! installs [`CountingAllocator`] as the global allocator and sets the budget
//! with [`set_memory_budget`]; a library user may do the same. Without the
//! counting allocator, no memory budget applies.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

static ALLOCATED: AtomicUsize = AtomicUsize::new(0);
static BUDGET: AtomicUsize = AtomicUsize::new(usize::MAX);

/// The default memory budget of the command line: 2 GiB, well inside a
/// machine of 4 GiB and inside a 4 GiB address-space limit.
pub const DEFAULT_MEMORY_BUDGET: usize = 2 << 30;

/// The system allocator, counting the bytes in use.
pub struct CountingAllocator;

// SAFETY: every call is forwarded to `System` with the same arguments; the
// counter is only arithmetic beside it.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            ALLOCATED.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as is.
        unsafe { System.dealloc(ptr, layout) };
        ALLOCATED.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            ALLOCATED.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            ALLOCATED.fetch_add(new_size, Ordering::Relaxed);
            ALLOCATED.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

/// Bytes in use (0 unless [`CountingAllocator`] is the global allocator).
pub fn allocated() -> usize {
    ALLOCATED.load(Ordering::Relaxed)
}

/// Sets the process-wide memory budget in bytes.
pub fn set_memory_budget(bytes: usize) {
    BUDGET.store(bytes, Ordering::Relaxed);
}

/// The process-wide memory budget in bytes (`usize::MAX`: none).
pub fn memory_budget() -> usize {
    BUDGET.load(Ordering::Relaxed)
}

/// A limit that was reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Limit {
    /// The deadline passed.
    #[error("the time limit (--timeout)")]
    Time,
    /// The memory budget was used up.
    #[error("the memory budget of {} MiB (--max-memory)", .0 >> 20)]
    Memory(usize),
}

/// The limit reached now, if any: the deadline, then the memory budget.
pub fn exceeded(deadline: Option<Instant>) -> Option<Limit> {
    if deadline.is_some_and(|t| Instant::now() > t) {
        return Some(Limit::Time);
    }
    let budget = memory_budget();
    (allocated() > budget).then_some(Limit::Memory(budget))
}

/// Whether `count` items of `size` bytes fit in what is left of the memory
/// budget: checked before a size derived from the input is allocated.
pub fn fits(count: usize, size: usize) -> bool {
    count
        .checked_mul(size.max(1))
        .is_some_and(|bytes| allocated().saturating_add(bytes) <= memory_budget())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_past_deadline_is_reported() {
        let past = Instant::now() - std::time::Duration::from_millis(1);
        assert_eq!(exceeded(Some(past)), Some(Limit::Time));
        assert_eq!(exceeded(None), None);
    }

    #[test]
    fn absurd_sizes_do_not_fit() {
        assert!(!fits(usize::MAX, 8));
        assert!(fits(10, 8));
    }
}
