//! `appraise fmt`: any text formats or is refused; what is formatted
//! formats to itself again and parses to the same tree.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        assert_eq!(appraise::fuzzing::format_text(text), Ok(()));
    }
});
