//! The parameter reader on any text: `Params::from_json` either gives a
//! validated parameter set or an error with a message; then the posture at
//! SWA 0 of an accepted set is found or refused. Neither may panic.
#![no_main]

use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    match Params::from_json("fuzz.json", text) {
        Ok(p) => {
            if let Ok(state) = Arm::new(p).start() {
                assert!(state.q.iter().all(|v| v.is_finite()), "a posture with a non-finite angle: {:?}", state.q);
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
