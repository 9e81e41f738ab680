//! Files that are either complete or absent, written through links and
//! devices, never over an input: [`whole_file::WholeFile`], under the name the
//! commands have always used. The inputs are registered where they are read
//! ([`read_input`]), so no command can replace its own parameter file or log.

pub use whole_file::{WholeFile as AtomicFile, read_input};

/// The most a parameter file may be \[bytes\]: its JSON is a few kilobytes.
pub const PARAMS_LIMIT: u64 = 1 << 20;
/// The most a rig log may be \[bytes\]: hours of a 1 kHz rig with many channels.
pub const LOG_LIMIT: u64 = 1 << 30;
