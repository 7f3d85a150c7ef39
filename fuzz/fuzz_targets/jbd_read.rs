//! Arbitrary bytes into the JBinaryData reader and the typed readers built on it; the
//! invariants (no panic, writer round trip) are in `isph::io::fuzzcheck`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    isph::io::fuzzcheck::check_bytes(data);
});
