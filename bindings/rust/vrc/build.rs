//! Gives this crate's tests and examples the rpath that vrc-sys found for a
//! shared libvrc outside the system folders (DEP_VRC_RPATH), so they run
//! without LD_LIBRARY_PATH. (Link arguments of a dependency's build script
//! reach only that dependency's own targets.)
use std::env;

fn main() {
    println!("cargo:rerun-if-env-changed=DEP_VRC_RPATH");
    println!("cargo:rerun-if-changed=build.rs");
    if let Some(dirs) = env::var_os("DEP_VRC_RPATH") {
        for d in env::split_paths(&dirs) {
            if !d.as_os_str().is_empty() {
                println!("cargo:rustc-link-arg=-Wl,-rpath,{}", d.display());
            }
        }
    }
}
