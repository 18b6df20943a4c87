//! Run reports: reading and verifying a report never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;

const SPEC: &str = "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }
workspace box [-10, 10]^2 region goal = box [4, 6]^2 obstacle wall = box [1, 2] x [-10, 8]
init [0, 0] spec G F goal & G !wall";

fuzz_target!(|data: &[u8]| {
    let problem = chainsynth::spec::parse("fuzz.spec", SPEC).expect("the fixed spec parses");
    let Ok(report) = serde_json::from_slice::<chainsynth::record::RunReport>(data) else { return };
    let _ = chainsynth::verify::verify_run_report(&problem, &report);
});
