//! Formulas: parsing never panics; accepted formulas round-trip and translate.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(f) = chainsynth::ltl::parse(text) {
            assert_eq!(chainsynth::ltl::parse(&f.to_string()).expect("printed formulas parse"), f);
            if f.size() <= 30 {
                let _ = chainsynth::automaton::translate(&f);
            }
        }
    }
});
