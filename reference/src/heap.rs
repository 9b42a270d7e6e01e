//! The process's heap kept across the frees of photo-sized arrays (glibc's `mallopt`).
//!
//! glibc's `malloc` serves every block of 128 KiB or more (a 2048² `f64` image is 32 MiB)
//! with its own `mmap` and gives it back with `munmap` as soon as it is freed, so the next
//! array of that size is faulted in again, 4 KiB page by page, and zeroed by the kernel.
//! Grading one 2048² photo spent as much CPU time in the kernel as in user mode (A1: 2.75 s
//! user, 6.03 s system), and time grew faster than the pixels. [`keep`] makes glibc serve
//! those blocks from its heap (`M_MMAP_MAX = 0`) and keep the heap's free top instead of
//! trimming it (`M_TRIM_THRESHOLD`), exactly what the tunables
//! `GLIBC_TUNABLES=glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=…` do: a freed image
//! is reused by the next one, with no page faults. The cost is resident memory the process
//! keeps after a free (measured by `cargo bench -p npar-grade --bench memory`, which prints
//! the peak and the user and system time of every grading run).
//!
//! Why not a crate: an allocator crate replaces glibc's whole `malloc` to change two of its
//! settings, and the usual ones (mimalloc, jemalloc) also hand large freed blocks back to the
//! kernel after a delay; `mallopt` is the documented interface for exactly this. It changes
//! where memory comes from, never a value, so outputs stay byte-identical. Elsewhere (macOS,
//! musl) [`keep`] does nothing.
//!
//! `NPAR_HEAP=glibc` in the environment leaves glibc's defaults: the memory bench grades each
//! photo both ways in one run, so the gain is measured against its baseline.

/// Asks glibc to keep freed photo-sized blocks in the heap for reuse. Call it first in
/// `main`, before any thread starts; calling it again changes nothing.
pub fn keep() {
    if std::env::var_os("NPAR_HEAP").is_some_and(|v| v == "glibc") {
        return;
    }
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes two of malloc's settings, under malloc's own lock; it
    // touches no memory of ours. A refused setting (return value 0) leaves glibc's default,
    // which is harmless, so the results are not checked.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}
