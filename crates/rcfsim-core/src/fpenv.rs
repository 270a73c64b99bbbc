//! Floating-point environment for a run: subnormal numbers are flushed to
//! zero.
//!
//! A signal that decays along a long line (an RC ladder driven at one end)
//! reaches values below 2.2e-308 at its far end; the triangular solves then
//! compute with subnormal numbers, which x86 processors handle ~100 times
//! slower than normal ones (measured here: a 10k-node ladder step went from
//! 0.3 ms to 2 ms). Such values are 300 orders of magnitude below any
//! tolerance, so during a run they are flushed to zero (SSE `FTZ` and
//! `DAZ`). The guard restores the caller's setting when dropped.

/// While alive, subnormal results and inputs are treated as zero on this
/// thread (x86-64; elsewhere it does nothing).
pub struct FlushSubnormals {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
}

impl FlushSubnormals {
    /// Set FTZ and DAZ.
    #[allow(deprecated)] // _mm_getcsr/_mm_setcsr: the std intrinsics for MXCSR
    pub fn new() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
            // SAFETY: SSE2 is part of x86-64; FTZ (bit 15) and DAZ (bit 6)
            // only change how subnormal numbers are treated.
            let saved = unsafe { _mm_getcsr() };
            unsafe { _mm_setcsr(saved | 0x8040) };
            FlushSubnormals { saved }
        }
        #[cfg(not(target_arch = "x86_64"))]
        FlushSubnormals {}
    }
}

impl Default for FlushSubnormals {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for FlushSubnormals {
    #[allow(deprecated)]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: restores the value read in `new`.
        unsafe {
            std::arch::x86_64::_mm_setcsr(self.saved)
        };
    }
}
