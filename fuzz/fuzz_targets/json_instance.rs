//! JSON instances: reading never panics; accepted instances write back equal,
//! and the decision (with small limits) never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(p) = chainsynth::spec::from_json("fuzz.json", text) {
            let again = chainsynth::spec::from_json("written.json", &chainsynth::spec::to_json(&p)).expect("written instances read");
            assert_eq!(again, p);
            let options = chainsynth::product::DecideOptions { max_cells: 5_000, deadline: None };
            let _ = chainsynth::product::decide(&p, &options);
        }
    }
});
