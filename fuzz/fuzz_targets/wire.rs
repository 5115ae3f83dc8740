#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| sphflume::fuzzing::wire(data));
