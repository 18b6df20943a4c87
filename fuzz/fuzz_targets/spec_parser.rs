//! Spec files: parsing never panics; an accepted file prints canonically and reads back equal.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(p) = chainsynth::spec::parse("fuzz.spec", text) {
            let printed = chainsynth::spec::print(&p);
            let again = chainsynth::spec::parse("printed.spec", &printed).expect("printed specs parse");
            assert_eq!(again, p);
        }
    }
});
