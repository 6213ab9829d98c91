//! Polling before blocking. A wake-up through the kernel costs tens of microseconds on a VM
//! (an idle vCPU halts at once, so a wake across vCPUs goes through the host), while a
//! receiver that polls sees a sample as soon as it lands in shared memory. The poll yields the
//! vCPU between looks, so a peer on the same vCPU (often the one that has to answer) still runs.

use std::time::{Duration, Instant};

/// Looks at `ready` until it says yes or `budget` passes, yielding the vCPU between looks.
/// Returns whether `ready` said yes; a zero budget looks once.
pub fn poll_until(budget: Duration, mut ready: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    loop {
        if ready() {
            return true;
        }
        if start.elapsed() >= budget {
            return false;
        }
        std::thread::yield_now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_when_ready_or_when_the_budget_is_spent() {
        let mut looks = 0;
        assert!(poll_until(Duration::from_secs(5), || {
            looks += 1;
            looks == 3
        }));
        assert_eq!(looks, 3);
        let mut looks = 0;
        assert!(!poll_until(Duration::ZERO, || {
            looks += 1;
            false
        }));
        assert_eq!(looks, 1);
        let start = Instant::now();
        assert!(!poll_until(Duration::from_millis(5), || false));
        assert!(start.elapsed() >= Duration::from_millis(5));
    }
}
