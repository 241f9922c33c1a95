//! The peak resident memory and the processor time of this process, shared by the benchmarks.

/// This process's `getrusage`, if the call succeeds.
fn usage() -> Option<libc::rusage> {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::zeroed();
    // SAFETY: getrusage writes a whole rusage into the pointer it is given.
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, usage.as_mut_ptr()) } == 0;
    // SAFETY: initialised by the successful call.
    ok.then(|| unsafe { usage.assume_init() })
}

/// The peak resident set of this process, in MiB (`ru_maxrss` is in KiB on Linux).
pub fn peak_resident_mib() -> f64 {
    usage().map_or(f64::NAN, |u| u.ru_maxrss as f64 / 1024.0)
}

/// The processor time (user and system) of `usage`, in seconds.
pub fn processor_seconds(usage: &libc::rusage) -> f64 {
    let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    seconds(usage.ru_utime) + seconds(usage.ru_stime)
}

/// The processor time this process has used so far, in seconds: on a loaded machine a
/// steadier figure than the wall time.
pub fn cpu_seconds() -> f64 {
    usage().map_or(f64::NAN, |u| processor_seconds(&u))
}
