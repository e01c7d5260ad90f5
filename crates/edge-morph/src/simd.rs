//! pulp's runtime dispatch to the widest vector instructions the CPU has: AVX-512 (x86-64-v4),
//! AVX2 (x86-64-v3) or the baseline. Canny's row loops run under it. Each level vectorises the
//! same operations in the same order across pixels, and no multiply and add are fused, so every
//! level gives the same bits. The tests pin each level in turn to check that.
//!
//! AVX-512 made the improved Otsu's stage 6 % faster than AVX2 on the 8 Mpx mosaic (an AMD
//! EPYC with AVX-512, one thread, minima of 10 runs, three rounds in turn: 122.6–126.0 ms
//! against 130.0–133.7 ms). The cores are no wider (Zen 4 runs a 512-bit operation as two
//! halves); twice the registers is the likely reason, not measured. Only measured on that Zen
//! 4; on Intel cores that lower their clock for 512-bit work it may pay less, or not at all.

/// Runs `op` under the widest instruction set the CPU has (in tests: the one pinned).
#[inline(always)]
pub(crate) fn dispatch<Op: pulp::WithSimd>(op: Op) -> Op::Output {
    #[cfg(test)]
    let arch = pinned::arch();
    #[cfg(not(test))]
    let arch = pulp::Arch::new();
    arch.dispatch(op)
}

#[cfg(test)]
pub(crate) mod pinned {
    //! One instruction set pinned for every dispatch of the process, one test at a time. Tests
    //! that run meanwhile see the pinned level too, which can only change their speed.

    use std::sync::atomic::{AtomicU8, Ordering};
    use std::sync::{Mutex, PoisonError};

    const WIDEST: u8 = 0;
    const BASELINE: u8 = 1;
    const AVX2: u8 = 2;

    static LEVEL: AtomicU8 = AtomicU8::new(WIDEST);
    static ONE_TEST_AT_A_TIME: Mutex<()> = Mutex::new(());

    pub(super) fn arch() -> pulp::Arch {
        match LEVEL.load(Ordering::Relaxed) {
            BASELINE => pulp::Arch::Scalar,
            #[cfg(target_arch = "x86_64")]
            AVX2 => pulp::x86::V3::try_new().map_or(pulp::Arch::Scalar, pulp::Arch::V3),
            _ => pulp::Arch::new(),
        }
    }

    /// `f`'s result under each instruction set (the widest the CPU has, AVX2 where it has
    /// it, and the baseline), named.
    pub(crate) fn on_every_level<T>(f: impl Fn() -> T) -> Vec<(&'static str, T)> {
        struct Unpin;
        impl Drop for Unpin {
            fn drop(&mut self) {
                LEVEL.store(WIDEST, Ordering::Relaxed);
            }
        }
        let _one = ONE_TEST_AT_A_TIME
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        let _unpin = Unpin;
        [("widest", WIDEST), ("AVX2", AVX2), ("baseline", BASELINE)]
            .into_iter()
            .map(|(name, level)| {
                LEVEL.store(level, Ordering::Relaxed);
                (name, f())
            })
            .collect()
    }
}
