//! `appraise lsp`'s message stream: any bytes (headers, lengths, JSON,
//! ids) are answered or refused without a panic, over an in-memory
//! connection.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    assert_eq!(appraise::fuzzing::lsp_stream(data), Ok(()));
});
