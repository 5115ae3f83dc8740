#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| sphflume_fmu::fuzzing::fmi(data));
