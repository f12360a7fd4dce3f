//! glibc's allocator settings for the binary: freed memory goes back to the kernel, so that
//! the resident figures of a run (and its footprint under a memory budget) are those of the
//! phase at hand, not of the phases before it.
//!
//! These are the binary's two `unsafe` blocks (glibc calls, Linux with glibc only); the
//! library denies `unsafe` outside `storage` and leaves the allocator policy to its users.

/// Serves every allocation of 256 KiB or more with its own memory map, returned to the kernel
/// when it is freed. glibc's default raises that threshold as large blocks are freed, up to
/// 32 MiB, after which the big buffers of one phase (the linking step's grid, the trees'
/// balls) are carved from arenas that keep their pages: measured on a 1M-triangle lattice,
/// the tightening phase then peaked at 121 MiB resident instead of 93 MiB.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub(crate) fn return_freed_memory() {
    // SAFETY: mallopt only sets one of glibc's allocator parameters; it is called first thing
    // in main, before any other thread exists or allocates.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub(crate) fn return_freed_memory() {}

/// Returns the free pages that glibc's arenas still hold to the kernel; called as each phase
/// of `hantun loops` begins. The blocks below the map threshold that one phase frees (the
/// worker threads' buffers of the linking step's strips and of the trees) stay resident in
/// their arenas, and the next phase allocates in others: measured on the 1M-triangle
/// lattice, the annotation phase then peaked at 53 MiB resident instead of 42 MiB, and
/// tightening at 53 MiB instead of 47 MiB. A trim took 0.01 to 1.5 ms there.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub(crate) fn trim_freed_memory() {
    // SAFETY: malloc_trim only releases free memory of glibc's arenas (taking each arena's
    // lock), which is safe to call from any thread at any time.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub(crate) fn trim_freed_memory() {}
