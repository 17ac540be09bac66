//! `corral::alloc`, tested from outside the library (moved from its source file: the
//! library is compiled once for the tests).

#[test]
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn glibc_takes_both_thresholds() {
    assert!(corral::alloc::keep_freed_memory());
    // and the allocator still works afterwards, for small and large blocks
    let big = vec![1u8; 64 << 20];
    assert_eq!(big.iter().map(|&b| b as usize).sum::<usize>(), 64 << 20);
}
