//! Allocator tuning for long runs.
//!
//! The controller's dual-number towers allocate and free buffers of a few hundred
//! kilobytes many times per right-hand side once N is in the hundreds. With glibc's
//! defaults, freeing such a buffer at the top of the heap returns the memory to the
//! kernel (trimming) or unmaps it, and the next allocation faults the same pages in again:
//! at N = 1024 that was half of the run time, most of it in the kernel
//! (`benches/rhs.rs`, group `rhs_large`). [`keep_freed_memory`] raises the trim and mmap
//! thresholds so freed memory stays with the process for reuse. It changes no result,
//! only where the allocator takes its memory from; elsewhere than on glibc it does
//! nothing.

/// Keep freed heap memory for reuse instead of returning it to the kernel at once
/// (glibc: `M_TRIM_THRESHOLD` 256 MiB, `M_MMAP_THRESHOLD` 32 MiB). Call once, before the
/// work starts; returns whether the allocator took both settings.
pub fn keep_freed_memory() -> bool {
    imp::keep_freed_memory()
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
mod imp {
    use std::ffi::c_int;

    // glibc's <malloc.h>
    const M_TRIM_THRESHOLD: c_int = -1;
    const M_MMAP_THRESHOLD: c_int = -3;

    extern "C" {
        fn mallopt(param: c_int, value: c_int) -> c_int;
    }

    pub fn keep_freed_memory() -> bool {
        // SAFETY: mallopt only changes two thresholds of the allocator's policy; it is
        // thread-safe in glibc and takes no pointers.
        unsafe { mallopt(M_TRIM_THRESHOLD, 256 << 20) == 1 && mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 }
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
mod imp {
    pub fn keep_freed_memory() -> bool {
        false
    }
}
