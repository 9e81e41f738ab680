//! The rig-log reader on any text: `log::parse` either gives a uniformly
//! sampled log of finite numbers or an error naming the line; an accepted log
//! is then identified with short Welch segments, which gives a fit or an
//! error. Nothing may panic.
#![no_main]

use arm_dynamics::identify::fit::FitOptions;
use arm_dynamics::identify::log::{Columns, parse};
use arm_dynamics::identify::welch::WelchOptions;
use arm_dynamics::identify::identify;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    match parse("fuzz.csv", text, &Columns::default()) {
        Ok(log) => {
            assert!(log.fs().is_finite() && log.fs() > 0.0, "fs = {}", log.fs());
            let welch = WelchOptions { segment: 16, ..WelchOptions::default() };
            if let Err(e) = identify(&log, &welch, &FitOptions::default()) {
                assert!(!e.to_string().is_empty());
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
