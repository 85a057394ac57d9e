//! The OBJ reader on arbitrary bytes: `read_scene` returns a scene or a typed error and
//! never panics; whatever it reads is inspected and, if a solid, fractured and checked.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shardkit_fuzz::read_and_use("obj", data);
});
