#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| photonlab_fuzz::csq(data));
