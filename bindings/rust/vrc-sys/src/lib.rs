//! Raw FFI declarations of libvrc, the volume ray-sample cache.
//!
//! Everything here mirrors `include/vrc/*.h` one to one: opaque handle
//! types, the option structs (`#[repr(C)]`), the enum constants and the
//! functions. Read the C headers for the contracts (ownership, error codes,
//! threading); the safe API is the `vrc` crate.
//!
//! The build script finds libvrc (`VRC_LIB_DIR`, then pkg-config, then
//! compiling the C sources of the vrc tree) and checks these declarations
//! against the headers; `cargo test -p vrc-sys` reports any difference in a
//! function type, field, size, alignment, offset or constant value.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case, missing_docs)]

mod bindings;
pub use bindings::*;

mod version {
    include!(concat!(env!("OUT_DIR"), "/version.rs"));
}
/// The version of the headers compiled against (from vrc/version.h).
pub use version::*;
