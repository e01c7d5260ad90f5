//! Many inputs at once: each in isolation (an error or even a panic costs only its own file),
//! and no more in flight than fit a memory budget.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::{Condvar, Mutex};

/// A memory budget shared by concurrent jobs: a job waits until its estimate fits beside the
/// others'; a job larger than the whole budget runs alone.
pub struct Budget {
    total: u64,
    in_use: Mutex<u64>,
    freed: Condvar,
}

impl Budget {
    /// A budget of `total` bytes.
    pub fn new(total: u64) -> Self {
        Self {
            total: total.max(1),
            in_use: Mutex::new(0),
            freed: Condvar::new(),
        }
    }

    /// Runs `job` once `estimate` bytes are free (or the budget is idle), then frees them.
    pub fn run<T>(&self, estimate: u64, job: impl FnOnce() -> T) -> T {
        let claim = estimate.min(self.total);
        {
            let mut in_use = self.in_use.lock().unwrap_or_else(|p| p.into_inner());
            while *in_use > 0 && *in_use + claim > self.total {
                in_use = self.freed.wait(in_use).unwrap_or_else(|p| p.into_inner());
            }
            *in_use += claim;
        }
        let out = job();
        *self.in_use.lock().unwrap_or_else(|p| p.into_inner()) -= claim;
        self.freed.notify_all();
        out
    }
}

/// The default budget: half the machine's memory (`MemTotal`), or 4 GiB where it is unknown.
pub fn default_budget() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024 / 2)
        })
        .unwrap_or(4 << 30)
}

/// This process's peak resident memory so far (`VmHWM`), where the system says (Linux).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A rough peak-memory estimate for detecting in `path`: decoded pixels × `bytes_per_pixel`
/// ([`sonar_detect::Detector::peak_bytes_per_pixel`]) for images whose header says their size,
/// else the file size × that (a recording's samples are at most a few bytes each, and each
/// becomes one 8-bit pixel).
pub fn estimate(path: &Path, bytes_per_pixel: u64) -> u64 {
    let pixels = image::image_dimensions(path)
        .map(|(w, h)| u64::from(w) * u64::from(h))
        .or_else(|_| std::fs::metadata(path).map(|m| m.len()))
        .unwrap_or(0);
    pixels.saturating_mul(bytes_per_pixel)
}

/// Runs `job`, turning a panic into an error message that names `what` as a bug.
pub fn isolated<T, E: std::fmt::Display>(
    what: &Path,
    job: impl FnOnce() -> Result<T, E>,
) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(job)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.to_string()),
        Err(panic) => {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!(
                "{}: internal error (a bug; please report it with this file): {message}",
                what.display()
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    #[test]
    fn jobs_never_exceed_the_budget_together() {
        let budget = Budget::new(100);
        let (now, peak) = (AtomicU64::new(0), AtomicU64::new(0));
        rayon::scope(|s| {
            for estimate in [60, 60, 30, 30, 500, 10] {
                let (budget, now, peak) = (&budget, &now, &peak);
                s.spawn(move |_| {
                    budget.run(estimate, || {
                        let claim = estimate.min(100);
                        let v = now.fetch_add(claim, Ordering::SeqCst) + claim;
                        peak.fetch_max(v, Ordering::SeqCst);
                        std::thread::sleep(std::time::Duration::from_millis(5));
                        now.fetch_sub(claim, Ordering::SeqCst);
                    })
                });
            }
        });
        assert!(peak.load(Ordering::SeqCst) <= 100);
    }

    #[test]
    fn a_panic_becomes_a_named_error() {
        let e = isolated::<(), String>(Path::new("bad.xtf"), || panic!("index out of range"))
            .unwrap_err();
        assert!(e.contains("bad.xtf") && e.contains("index out of range") && e.contains("bug"));
    }
}
