//! The scheduler slice a latency-sensitive process asks for. Linux's EEVDF scheduler (6.12
//! and later) takes a fair task's slice from `sched_attr::sched_runtime`: a shorter slice
//! gives the task an earlier virtual deadline, so when a message wakes it on a vCPU where a
//! peer computes, it runs at once instead of waiting out the peer's slice. Its share of the
//! CPU does not change. Older kernels ignore the request.

use std::time::Duration;

/// The environment variable through which the supervisor passes a process's slice,
/// microseconds (the pipeline config's `[[process]] env`).
pub const SLICE_US: &str = "GLANCE_SLICE_US";

/// The slices the kernel accepts, 0.1 to 100 ms, in microseconds.
pub const SLICES_US: std::ops::RangeInclusive<u64> = 100..=100_000;

/// Why a slice was not applied.
#[derive(Debug, thiserror::Error)]
pub enum SliceError {
    /// The variable is not a number of microseconds in the kernel's range.
    #[error("{SLICE_US}={value:?}: expected microseconds from 100 to 100000")]
    Invalid {
        /// What the variable held.
        value: String,
    },
    /// The kernel refused the call.
    #[error("sched_setattr refused a slice of {slice_us} us: {source}")]
    Refused {
        /// The slice asked for.
        slice_us: u64,
        /// The system error.
        source: std::io::Error,
    },
}

/// Asks for `slice` for the calling thread, keeping its policy and nice value. Threads it
/// creates afterwards inherit it.
pub fn request_slice(slice: Duration) -> Result<(), SliceError> {
    let slice_us = u64::try_from(slice.as_micros()).unwrap_or(u64::MAX);
    if !SLICES_US.contains(&slice_us) {
        return Err(SliceError::Invalid {
            value: slice_us.to_string(),
        });
    }
    let size = std::mem::size_of::<libc::sched_attr>() as u32;
    // SAFETY: an all-zero sched_attr is valid; the kernel writes at most `size` bytes into it.
    let mut attr: libc::sched_attr = unsafe { std::mem::zeroed() };
    let refused = |source| SliceError::Refused { slice_us, source };
    // SAFETY: pid 0 is the calling thread; `attr` outlives both calls and `size` is its size.
    let got = unsafe { libc::syscall(libc::SYS_sched_getattr, 0, &mut attr, size, 0) };
    if got != 0 {
        return Err(refused(std::io::Error::last_os_error()));
    }
    attr.size = size;
    attr.sched_runtime = slice_us * 1000;
    let set = unsafe { libc::syscall(libc::SYS_sched_setattr, 0, &attr, 0) };
    if set != 0 {
        return Err(refused(std::io::Error::last_os_error()));
    }
    Ok(())
}

/// Applies the slice [`SLICE_US`] names, if any: a process calls it first, before it starts
/// threads. Returns the slice applied.
pub fn apply_from_env() -> Result<Option<Duration>, SliceError> {
    let Ok(value) = std::env::var(SLICE_US) else {
        return Ok(None);
    };
    let slice_us: u64 = value
        .trim()
        .parse()
        .ok()
        .filter(|us| SLICES_US.contains(us))
        .ok_or_else(|| SliceError::Invalid {
            value: value.clone(),
        })?;
    let slice = Duration::from_micros(slice_us);
    request_slice(slice)?;
    Ok(Some(slice))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slice_outside_the_kernels_range_is_refused_by_value() {
        for slice in [Duration::from_micros(50), Duration::from_secs(1)] {
            let err = request_slice(slice).unwrap_err();
            assert!(matches!(err, SliceError::Invalid { .. }), "{err}");
        }
    }

    #[test]
    fn a_slice_is_set_on_the_calling_thread() {
        // A thread of its own, so the test runner's threads keep their slice.
        std::thread::spawn(|| {
            let runtime = || {
                let size = std::mem::size_of::<libc::sched_attr>() as u32;
                // SAFETY: as in request_slice.
                let mut attr: libc::sched_attr = unsafe { std::mem::zeroed() };
                let got = unsafe { libc::syscall(libc::SYS_sched_getattr, 0, &mut attr, size, 0) };
                assert_eq!(got, 0);
                attr.sched_runtime
            };
            let before = runtime();
            request_slice(Duration::from_micros(300)).unwrap();
            // A kernel without custom fair slices reports none before or after.
            if before != 0 {
                assert_eq!(runtime(), 300_000);
            }
        })
        .join()
        .unwrap();
    }
}
