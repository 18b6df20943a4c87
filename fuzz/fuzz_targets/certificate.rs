//! Certificates: reading and verifying one never panics, for box and plane
//! (polygon) witnesses and refutations alike.
#![no_main]
use libfuzzer_sys::fuzz_target;

const SPEC: &str = "system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }
workspace box [-10, 10]^2 region goal_0 = box [5, 7]^2
obstacle ramp = polytope { [1, 1] <= 4; [-1, 0] <= 0; [0, -1] <= 0 }
init [-5, -5] spec G F goal_0";

fuzz_target!(|data: &[u8]| {
    let problem = chainsynth::spec::parse("fuzz.spec", SPEC).expect("the fixed spec parses");
    let Ok(cert) = serde_json::from_slice::<chainsynth::certificate::Certificate>(data) else { return };
    let _ = chainsynth::verify::verify_certificate(&problem, &cert);
});
