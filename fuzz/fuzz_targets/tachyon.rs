#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| lucent_fuzz::tachyon(data));
