//! Finds or builds libvrc, then checks src/bindings.rs against the C headers.
//!
//! Where libvrc comes from, first match wins:
//! 1. `VRC_LIB_DIR` (the folder holding libvrc.so), with the headers from
//!    `VRC_INCLUDE_DIR` (the folder holding `vrc/vrc.h`; several may be given
//!    as a path list) or else from this source tree. Relative paths are
//!    taken from the workspace root, bindings/rust.
//! 2. pkg-config (the `pkg-config` program, or `PKG_CONFIG`; honours
//!    `PKG_CONFIG_PATH`): package `vrc` or `vrc-uninstalled`, version
//!    >= 0.1 and < 1.0. Skipped when `VRC_SYS_NO_PKG_CONFIG` is set.
//! 3. The C sources of this tree (`lib/`, or `VRC_SOURCE_DIR/lib`),
//!    compiled with the system C compiler (`CC`, default `cc`) and archived
//!    with `AR` (default `ar`) into a static library in OUT_DIR. Set
//!    `VRC_SYS_BUILD_FROM_SOURCE` to skip 1 and 2.
//!
//! A shared library outside the system folders gets an rpath
//! (`-Wl,-rpath,<dir>`) on this crate's own test binaries; the folders are
//! also passed on to dependents as `DEP_VRC_RPATH` (the `vrc` crate's build
//! script adds the same rpath to its tests and examples).
//!
//! The check: the headers are parsed (functions, structs and their fields,
//! enums, typedefs, `#define` constants) and so is src/bindings.rs. A C
//! program is generated that only compiles if every declared Rust type
//! matches its C counterpart (each field's and each function's type is
//! assigned to a pointer of the type translated from Rust, with -Werror);
//! run, it prints Rust test code comparing every size, alignment, offset
//! and constant. Whatever is missing on either side becomes a failing test.
//! The result is OUT_DIR/layout_tests.rs, included by tests/layout.rs.

use std::collections::BTreeMap;
use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Accepted library versions: MIN <= version < MAX.
const MIN_VERSION: [u32; 3] = [0, 1, 0];
const MAX_VERSION: [u32; 3] = [1, 0, 0];

/// Optional third-party libraries of the C sources: (pkg-config module,
/// define the sources test).
const OPTIONAL_DEPS: &[(&str, &str)] = &[
    ("libpng", "VRC_HAVE_PNG"),
    ("zlib", "VRC_HAVE_ZLIB"),
    ("libcjson", "VRC_HAVE_CJSON"),
    ("expat", "VRC_HAVE_EXPAT"),
    ("OpenEXR >= 3.1", "VRC_HAVE_EXR"),
];

struct Found {
    how: &'static str,
    /// Folders searched for `vrc/vrc.h` and the generated `version.h`.
    include_dirs: Vec<PathBuf>,
    /// Folders of a shared libvrc that need an rpath.
    rpath_dirs: Vec<PathBuf>,
}

fn main() {
    let manifest_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    for var in [
        "VRC_LIB_DIR",
        "VRC_INCLUDE_DIR",
        "VRC_SOURCE_DIR",
        "VRC_SYS_BUILD_FROM_SOURCE",
        "VRC_SYS_NO_PKG_CONFIG",
        "VRC_SYS_NO_RPATH",
        "PKG_CONFIG",
        "PKG_CONFIG_PATH",
        "PKG_CONFIG_LIBDIR",
        "PKG_CONFIG_SYSROOT_DIR",
        "CC",
        "AR",
        "CFLAGS",
    ] {
        println!("cargo:rerun-if-env-changed={}", var);
    }
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/bindings.rs");

    let source_root = match env::var_os("VRC_SOURCE_DIR") {
        Some(d) => from_workspace(&manifest_dir, PathBuf::from(d)),
        None => manifest_dir.join("..").join("..").join(".."),
    };
    let source_include = source_root.join("include");

    let from_source = env::var_os("VRC_SYS_BUILD_FROM_SOURCE").is_some();
    let found = if from_source {
        build_from_source(&source_root, &out_dir)
    } else if let Some(lib_dir) = env::var_os("VRC_LIB_DIR") {
        from_lib_dir(from_workspace(&manifest_dir, PathBuf::from(lib_dir)), &source_include, &manifest_dir)
    } else if let Some(f) = from_pkg_config() {
        f
    } else {
        build_from_source(&source_root, &out_dir)
    };

    // Headers and version.h.
    let header_dir = found.include_dirs.iter().find(|d| d.join("vrc").join("vrc.h").is_file()).cloned();
    let gen_dir = out_dir.join("gen");
    let mut include_dirs = found.include_dirs.clone();
    let mut headers: Vec<PathBuf> = Vec::new();
    if let Some(hd) = &header_dir {
        println!("cargo:include={}", hd.display());
        let vdir = hd.join("vrc");
        // version.h includes "common.h" from wherever it was generated.
        if !include_dirs.contains(&vdir) {
            include_dirs.push(vdir.clone());
        }
        println!("cargo:rerun-if-changed={}", vdir.display());
        let mut names: Vec<PathBuf> =
            fs::read_dir(&vdir).map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.path()).collect()).unwrap_or_default();
        names.retain(|p| p.extension().map_or(false, |e| e == "h"));
        names.sort();
        for h in &names {
            println!("cargo:rerun-if-changed={}", h.display());
        }
        headers.extend(names);
        let have_version =
            include_dirs.iter().any(|d| d.join("vrc").join("version.h").is_file() || d.join("version.h").is_file());
        if !have_version {
            let input = vdir.join("version.h.in");
            if input.is_file() {
                let v = generate_version_h(&input, &source_root, &gen_dir.join("vrc"));
                include_dirs.push(gen_dir.join("vrc"));
                include_dirs.push(gen_dir.clone());
                headers.push(v);
            }
        } else if !headers.iter().any(|h| h.file_name().map_or(false, |n| n == "version.h")) {
            for d in &include_dirs {
                for cand in [d.join("vrc").join("version.h"), d.join("version.h")] {
                    if cand.is_file() && !headers.iter().any(|h| h == &cand) {
                        headers.push(cand);
                    }
                }
                if headers.iter().any(|h| h.file_name().map_or(false, |n| n == "version.h")) {
                    break;
                }
            }
        }
    }

    // Parse both sides.
    let mut c = CApi::default();
    for h in &headers {
        match fs::read_to_string(h) {
            Ok(text) => parse_header(&text, &h.file_name().unwrap().to_string_lossy(), &mut c),
            Err(e) => panic!("vrc-sys: cannot read {}: {}", h.display(), e),
        }
    }
    let rust_text =
        fs::read_to_string(manifest_dir.join("src").join("bindings.rs")).expect("vrc-sys: cannot read src/bindings.rs");
    let mut rust = parse_rust(&rust_text);

    // Version constants (OUT_DIR/version.rs), from the header compiled against.
    let version = write_version_rs(&c, &out_dir);
    for name in VERSION_CONSTS {
        rust.consts.insert(name.to_string(), String::new());
    }
    if found.how != "pkg-config" {
        // pkg-config checked its own range; check the headers' version here.
        if version < MIN_VERSION || version >= MAX_VERSION {
            println!(
                "cargo:warning=vrc-sys: the vrc headers are version {}.{}.{}, outside the supported {}.{}..{}.{}",
                version[0], version[1], version[2], MIN_VERSION[0], MIN_VERSION[1], MAX_VERSION[0], MAX_VERSION[1]
            );
        }
    }

    let tests = generate_checks(&c, &rust, header_dir.is_some(), &include_dirs, &out_dir);
    fs::write(out_dir.join("layout_tests.rs"), tests).expect("write layout_tests.rs");

    // rpath for a shared libvrc outside the system folders.
    let unix = env::var("CARGO_CFG_TARGET_FAMILY").map_or(false, |f| f.split(',').any(|x| x == "unix"));
    let rpaths: Vec<PathBuf> = if env::var_os("VRC_SYS_NO_RPATH").is_some() || !unix {
        Vec::new()
    } else {
        found.rpath_dirs.iter().filter(|d| !is_system_dir(d)).cloned().collect()
    };
    for d in &rpaths {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", d.display());
    }
    if !rpaths.is_empty() {
        if let Ok(joined) = env::join_paths(&rpaths) {
            println!("cargo:rpath={}", joined.to_string_lossy());
        }
    }
    println!("cargo:how={}", found.how);
}

// ---------------------------------------------------------------------------
// Finding the library

fn has_shared_lib(dir: &Path) -> bool {
    ["libvrc.so", "libvrc.dylib", "vrc.lib", "vrc.dll.a", "libvrc.dll.a"].iter().any(|n| dir.join(n).exists())
}

/// Build scripts run in the package folder, not where cargo was started, so
/// a relative `VRC_LIB_DIR` / `VRC_INCLUDE_DIR` is taken from the workspace
/// root (bindings/rust), where `cargo test` is meant to be run.
fn from_workspace(manifest_dir: &Path, p: PathBuf) -> PathBuf {
    if p.is_absolute() {
        p
    } else {
        manifest_dir.join("..").join(p)
    }
}

fn from_lib_dir(lib_dir: PathBuf, source_include: &Path, manifest_dir: &Path) -> Found {
    let lib_dir = lib_dir.canonicalize().unwrap_or(lib_dir);
    if !has_shared_lib(&lib_dir) {
        panic!(
            "vrc-sys: VRC_LIB_DIR={} holds no shared libvrc (libvrc.so, libvrc.dylib or vrc.lib); \
             build it with `meson setup build && ninja -C build` and point VRC_LIB_DIR at build/lib",
            lib_dir.display()
        );
    }
    println!("cargo:rustc-link-search=native={}", lib_dir.display());
    println!("cargo:rustc-link-lib=dylib=vrc");
    let mut include_dirs: Vec<PathBuf> = match env::var_os("VRC_INCLUDE_DIR") {
        Some(v) => env::split_paths(&v).map(|p| from_workspace(manifest_dir, p)).collect(),
        None => Vec::new(),
    };
    if include_dirs.is_empty() {
        include_dirs.push(source_include.to_path_buf());
        // A meson build folder keeps the generated version.h beside lib/.
        if let Some(parent) = lib_dir.parent() {
            include_dirs.push(parent.join("include"));
            include_dirs.push(parent.join("include").join("vrc"));
        }
    }
    include_dirs.retain(|d| d.is_dir());
    Found { how: "VRC_LIB_DIR", include_dirs, rpath_dirs: vec![lib_dir] }
}

fn pkg_config_program() -> String {
    env::var("PKG_CONFIG").unwrap_or_else(|_| "pkg-config".to_string())
}

/// Runs pkg-config; Some(stdout) on success.
fn pkg_config(args: &[&str]) -> Option<String> {
    let out = Command::new(pkg_config_program()).args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn parse_version(s: &str) -> [u32; 3] {
    let mut v = [0u32; 3];
    for (i, part) in s.trim().split('.').take(3).enumerate() {
        let digits: String = part.chars().take_while(|c| c.is_ascii_digit()).collect();
        v[i] = digits.parse().unwrap_or(0);
    }
    v
}

fn from_pkg_config() -> Option<Found> {
    if env::var_os("VRC_SYS_NO_PKG_CONFIG").is_some() {
        return None;
    }
    let min = format!("--atleast-version={}.{}", MIN_VERSION[0], MIN_VERSION[1]);
    for name in ["vrc", "vrc-uninstalled"] {
        if pkg_config(&[&min, name]).is_none() {
            continue;
        }
        let ver_s = pkg_config(&["--modversion", name]).unwrap_or_default();
        let ver = parse_version(&ver_s);
        if ver >= MAX_VERSION {
            println!(
                "cargo:warning=vrc-sys: pkg-config found {} {}, but only versions below {}.{} are supported; ignored",
                name, ver_s, MAX_VERSION[0], MAX_VERSION[1]
            );
            continue;
        }
        let libs_l = pkg_config(&["--libs-only-L", name]).unwrap_or_default();
        let libs = pkg_config(&["--libs-only-l", name]).unwrap_or_default();
        let cflags = pkg_config(&["--cflags-only-I", name]).unwrap_or_default();
        let mut rpath_dirs = Vec::new();
        for tok in libs_l.split_whitespace() {
            if let Some(d) = tok.strip_prefix("-L") {
                println!("cargo:rustc-link-search=native={}", d);
                rpath_dirs.push(PathBuf::from(d));
            }
        }
        let mut linked_vrc = false;
        for tok in libs.split_whitespace() {
            if let Some(l) = tok.strip_prefix("-l") {
                linked_vrc |= l == "vrc";
                println!("cargo:rustc-link-lib={}", l);
            }
        }
        if !linked_vrc {
            println!("cargo:rustc-link-lib=dylib=vrc");
        }
        let include_dirs = cflags.split_whitespace().filter_map(|t| t.strip_prefix("-I")).map(PathBuf::from).collect();
        return Some(Found { how: "pkg-config", include_dirs, rpath_dirs });
    }
    None
}

fn is_system_dir(d: &Path) -> bool {
    let s = d.to_string_lossy();
    let s = s.trim_end_matches('/');
    ["/lib", "/lib64", "/usr/lib", "/usr/lib64", "/lib32", "/usr/lib32"].contains(&s)
        || (s.starts_with("/usr/lib/") || s.starts_with("/lib/")) && s.matches('/').count() == 3 && s.ends_with("-gnu")
}

/// A command from an env var that may hold arguments ("ccache gcc").
fn tool(vars: &[String], default: &str) -> (String, Vec<String>) {
    for v in vars {
        println!("cargo:rerun-if-env-changed={}", v);
        if let Ok(val) = env::var(v) {
            let mut parts = val.split_whitespace().map(String::from);
            if let Some(prog) = parts.next() {
                return (prog, parts.collect());
            }
        }
    }
    (default.to_string(), Vec::new())
}

fn target_vars(base: &str) -> Vec<String> {
    let target = env::var("TARGET").unwrap_or_default();
    vec![
        format!("{}_{}", base, target),
        format!("{}_{}", base, target.replace('-', "_")),
        format!("TARGET_{}", base),
        base.to_string(),
    ]
}

fn c_compiler() -> (String, Vec<String>) {
    tool(&target_vars("CC"), "cc")
}

/// The library's sources as lib/meson.build lists them (`lib_sources =
/// files(...)` and `lib_sources += files(...)`), or every lib/*.c.
fn library_sources(lib_dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(text) = fs::read_to_string(lib_dir.join("meson.build")) {
        let mut rest = text.as_str();
        while let Some(pos) = rest.find("lib_sources") {
            rest = &rest[pos + "lib_sources".len()..];
            let trimmed = rest.trim_start();
            let after_op = if let Some(r) = trimmed.strip_prefix("+=") {
                r
            } else if let Some(r) = trimmed.strip_prefix('=') {
                r
            } else {
                continue;
            };
            let after_op = after_op.trim_start();
            if let Some(args) = after_op.strip_prefix("files(") {
                if let Some(end) = args.find(')') {
                    for item in args[..end].split(',') {
                        let item = item.trim().trim_matches('\'').trim_matches('"');
                        if item.ends_with(".c") {
                            out.push(lib_dir.join(item));
                        }
                    }
                }
            }
        }
    }
    if out.is_empty() {
        if let Ok(rd) = fs::read_dir(lib_dir) {
            out = rd
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.extension().map_or(false, |e| e == "c"))
                .collect();
            out.sort();
        }
    }
    out
}

fn build_from_source(root: &Path, out_dir: &Path) -> Found {
    let lib_dir = root.join("lib");
    let include = root.join("include");
    let sources = library_sources(&lib_dir);
    if sources.is_empty() {
        panic!(
            "vrc-sys: no libvrc found: set VRC_LIB_DIR (the folder of libvrc.so), make pkg-config find `vrc` \
             (PKG_CONFIG_PATH), or build inside the vrc source tree (looked for C sources in {})",
            lib_dir.display()
        );
    }
    println!("cargo:rerun-if-changed={}", lib_dir.display());
    println!("cargo:rerun-if-changed={}", lib_dir.join("meson.build").display());
    for s in &sources {
        println!("cargo:rerun-if-changed={}", s.display());
    }
    if let Ok(rd) = fs::read_dir(&lib_dir) {
        for p in rd.filter_map(|e| e.ok()).map(|e| e.path()) {
            if p.extension().map_or(false, |e| e == "h") {
                println!("cargo:rerun-if-changed={}", p.display());
            }
        }
    }
    let gen_vrc = out_dir.join("gen").join("vrc");
    generate_version_h(&include.join("vrc").join("version.h.in"), root, &gen_vrc);

    let all_text: String = sources.iter().filter_map(|s| fs::read_to_string(s).ok()).collect();
    let (cc, cc_args) = c_compiler();
    let mut flags: Vec<String> = cc_args;
    for f in [
        "-std=c99",
        "-O2",
        "-fPIC",
        "-pthread",
        "-fvisibility=hidden",
        "-ffp-contract=off",
        "-fno-math-errno",
        "-DVRC_BUILDING_LIBRARY",
        "-D_POSIX_C_SOURCE=200809L",
    ] {
        flags.push(f.to_string());
    }
    for d in [include.clone(), include.join("vrc"), gen_vrc.clone(), lib_dir.clone()] {
        flags.push(format!("-I{}", d.display()));
    }
    let mut link_libs: Vec<String> = Vec::new();
    let mut link_dirs: Vec<String> = Vec::new();
    for (module, define) in OPTIONAL_DEPS {
        if !all_text.contains(define) || env::var_os("VRC_SYS_NO_PKG_CONFIG").is_some() {
            continue;
        }
        let name = module.split_whitespace().next().unwrap();
        if pkg_config(&["--exists", module]).is_none() {
            println!("cargo:warning=vrc-sys: {} not found by pkg-config; building libvrc without it", name);
            continue;
        }
        flags.push(format!("-D{}=1", define));
        let cf = pkg_config(&["--cflags", name]).unwrap_or_default();
        flags.extend(cf.split_whitespace().map(String::from));
        let libs = pkg_config(&["--libs", name]).unwrap_or_default();
        for tok in libs.split_whitespace() {
            if let Some(d) = tok.strip_prefix("-L") {
                link_dirs.push(d.to_string());
            } else if let Some(l) = tok.strip_prefix("-l") {
                link_libs.push(l.to_string());
            }
        }
    }
    if let Ok(cflags) = env::var("CFLAGS") {
        flags.extend(cflags.split_whitespace().map(String::from));
    }

    // Compile on NUM_JOBS threads.
    let obj_dir = out_dir.join("obj");
    fs::create_dir_all(&obj_dir).expect("create OUT_DIR/obj");
    let jobs: usize = env::var("NUM_JOBS").ok().and_then(|j| j.parse().ok()).unwrap_or(2).max(1);
    let next = AtomicUsize::new(0);
    let errors: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let objects: Vec<PathBuf> =
        sources.iter().map(|s| obj_dir.join(format!("{}.o", s.file_stem().unwrap().to_string_lossy()))).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(sources.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= sources.len() {
                    break;
                }
                let res = Command::new(&cc).args(&flags).arg("-c").arg(&sources[i]).arg("-o").arg(&objects[i]).output();
                match res {
                    Ok(o) if o.status.success() => {}
                    Ok(o) => errors.lock().unwrap().push(format!(
                        "{} {}: {}",
                        cc,
                        sources[i].display(),
                        String::from_utf8_lossy(&o.stderr)
                    )),
                    Err(e) => errors.lock().unwrap().push(format!("cannot run the C compiler `{}`: {}", cc, e)),
                }
            });
        }
    });
    let errors = errors.into_inner().unwrap();
    if !errors.is_empty() {
        panic!(
            "vrc-sys: compiling libvrc from source failed (set CC, or use VRC_LIB_DIR / pkg-config):\n{}",
            errors.join("\n")
        );
    }
    let (ar, ar_args) = tool(&target_vars("AR"), "ar");
    let archive = out_dir.join("libvrc.a");
    let _ = fs::remove_file(&archive);
    let status = Command::new(&ar).args(&ar_args).arg("crs").arg(&archive).args(&objects).status();
    match status {
        Ok(s) if s.success() => {}
        other => panic!("vrc-sys: `{} crs {}` failed: {:?}", ar, archive.display(), other),
    }
    println!("cargo:rustc-link-search=native={}", out_dir.display());
    println!("cargo:rustc-link-lib=static=vrc");
    for d in link_dirs {
        println!("cargo:rustc-link-search=native={}", d);
    }
    for l in link_libs {
        println!("cargo:rustc-link-lib={}", l);
    }
    let target_os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    if target_os != "windows" && target_os != "macos" {
        println!("cargo:rustc-link-lib=m");
    }
    println!("cargo:rustc-link-lib=pthread");
    Found { how: "source", include_dirs: vec![include, out_dir.join("gen"), gen_vrc], rpath_dirs: Vec::new() }
}

/// The project version and ABI number from meson.build (`version : 'x.y.z'`,
/// `abi_version = 'n'`), else this crate's version and ABI 0.
fn project_version(root: &Path) -> (String, String) {
    let mut version = env::var("CARGO_PKG_VERSION").unwrap_or_else(|_| "0.1.0".to_string());
    let mut abi = "0".to_string();
    if let Ok(text) = fs::read_to_string(root.join("meson.build")) {
        let quoted_after = |key: &str, sep: char| -> Option<String> {
            let pos = text.find(key)?;
            let rest = text[pos + key.len()..].trim_start().strip_prefix(sep)?.trim_start();
            let rest = rest.strip_prefix('\'')?;
            Some(rest[..rest.find('\'')?].to_string())
        };
        if let Some(v) = quoted_after("version", ':') {
            version = v;
        }
        if let Some(a) = quoted_after("abi_version", '=') {
            abi = a;
        }
        println!("cargo:rerun-if-changed={}", root.join("meson.build").display());
    }
    (version, abi)
}

fn generate_version_h(input: &Path, root: &Path, dir: &Path) -> PathBuf {
    let text = fs::read_to_string(input).unwrap_or_else(|e| panic!("vrc-sys: cannot read {}: {}", input.display(), e));
    println!("cargo:rerun-if-changed={}", input.display());
    let (version, abi) = project_version(root);
    let v = parse_version(&version);
    let out = text
        .replace("@VRC_VERSION_MAJOR@", &v[0].to_string())
        .replace("@VRC_VERSION_MINOR@", &v[1].to_string())
        .replace("@VRC_VERSION_PATCH@", &v[2].to_string())
        .replace("@VRC_VERSION@", &version)
        .replace("@VRC_ABI_VERSION@", &abi);
    fs::create_dir_all(dir).expect("create version.h folder");
    let path = dir.join("version.h");
    fs::write(&path, out).expect("write version.h");
    path
}

// ---------------------------------------------------------------------------
// The C side: a small parser for the shapes the vrc headers use.

#[derive(Default)]
struct CApi {
    /// struct name -> (header, field names in order)
    structs: BTreeMap<String, (String, Vec<String>)>,
    /// opaque struct typedefs
    opaque: BTreeMap<String, String>,
    /// enum and function-pointer typedef names
    typedefs: BTreeMap<String, String>,
    /// enum typedefs (a subset of typedefs)
    enums: Vec<String>,
    /// constant name -> (header, value text); enumerators too
    consts: BTreeMap<String, (String, String)>,
    functions: BTreeMap<String, String>,
}

fn strip_c_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    let mut in_str = false;
    while i < b.len() {
        if in_str {
            out.push(b[i] as char);
            if b[i] == b'\\' && i + 1 < b.len() {
                out.push(b[i + 1] as char);
                i += 2;
                continue;
            }
            if b[i] == b'"' {
                in_str = false;
            }
            i += 1;
        } else if b[i] == b'"' {
            in_str = true;
            out.push('"');
            i += 1;
        } else if b[i] == b'/' && i + 1 < b.len() && b[i + 1] == b'*' {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            // keep line structure for the preprocessor lines
            for &c in &b[i..end.min(b.len())] {
                if c == b'\n' {
                    out.push('\n');
                }
            }
            out.push(' ');
            i = end;
        } else if b[i] == b'/' && i + 1 < b.len() && b[i + 1] == b'/' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The declared name of one C declarator such as `int32_t dims[3]`,
/// `*ptr`, `(*cb)(double)`.
fn declarator_name(decl: &str) -> Option<String> {
    let decl = decl.trim();
    if let Some(p) = decl.find("(*") {
        let name: String = decl[p + 2..].trim_start().chars().take_while(|&c| is_ident_char(c)).collect();
        return if name.is_empty() { None } else { Some(name) };
    }
    let decl = match decl.find('[') {
        Some(p) => &decl[..p],
        None => decl,
    };
    let name: String = decl.trim_end().chars().rev().take_while(|&c| is_ident_char(c)).collect();
    let name: String = name.chars().rev().collect();
    if name.is_empty() {
        None
    } else {
        Some(name)
    }
}

/// Index of the bracket closing the one opening at `open`.
fn matching(text: &str, open: usize, o: char, c: char) -> Option<usize> {
    let mut depth = 0i32;
    for (i, ch) in text[open..].char_indices() {
        if ch == o {
            depth += 1;
        } else if ch == c {
            depth -= 1;
            if depth == 0 {
                return Some(open + i);
            }
        }
    }
    None
}

fn parse_header(raw: &str, file: &str, api: &mut CApi) {
    let text = strip_c_comments(raw).replace("\\\r\n", " ").replace("\\\n", " ");
    let mut code = String::new();
    for line in text.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix('#') {
            let rest = rest.trim_start();
            if let Some(def) = rest.strip_prefix("define") {
                let def = def.trim_start();
                let name: String = def.chars().take_while(|&c| is_ident_char(c)).collect();
                let after = &def[name.len()..];
                if !name.starts_with("VRC_") || name.ends_with("_H") || after.starts_with('(') {
                    continue;
                }
                let value = after.trim();
                let usable = !value.is_empty()
                    && !value.contains('{')
                    && !value.contains('}')
                    && !value.starts_with("__")
                    && !value.starts_with("extern");
                if usable {
                    api.consts.entry(name).or_insert_with(|| (file.to_string(), value.to_string()));
                }
            }
            continue;
        }
        code.push_str(line);
        code.push('\n');
    }
    // typedef struct / enum bodies, opaque typedefs, function-pointer typedefs
    let mut rest = code.as_str();
    while let Some(pos) = rest.find("typedef") {
        let after = &rest[pos + "typedef".len()..];
        let end_semicolon = match after.find(';') {
            Some(e) => e,
            None => break,
        };
        let brace = after.find('{');
        let t = after.trim_start();
        if (t.starts_with("struct") || t.starts_with("enum")) && brace.map_or(false, |b| b < end_semicolon) {
            let is_enum = t.starts_with("enum");
            let b = brace.unwrap();
            let close = match matching(after, b, '{', '}') {
                Some(c) => c,
                None => break,
            };
            let body = &after[b + 1..close];
            let tail = &after[close + 1..];
            let semi = tail.find(';').unwrap_or(tail.len());
            let name = tail[..semi].trim().to_string();
            if is_enum {
                api.typedefs.insert(name.clone(), file.to_string());
                api.enums.push(name.clone());
                for item in body.split(',') {
                    let ename: String = item.trim().chars().take_while(|&c| is_ident_char(c)).collect();
                    if !ename.is_empty() {
                        let value = item.split('=').nth(1).map(|v| v.trim().to_string()).unwrap_or_default();
                        api.consts.insert(ename, (file.to_string(), value));
                    }
                }
            } else {
                let mut fields = Vec::new();
                for decl in body.split(';') {
                    let decl = decl.trim();
                    if decl.is_empty() {
                        continue;
                    }
                    let mut parts = decl.split(',');
                    if let Some(first) = parts.next() {
                        if let Some(n) = declarator_name(first) {
                            fields.push(n);
                        }
                    }
                    for p in parts {
                        if let Some(n) = declarator_name(p) {
                            fields.push(n);
                        }
                    }
                }
                api.structs.insert(name, (file.to_string(), fields));
            }
            rest = &tail[semi.min(tail.len())..];
        } else {
            let decl = &after[..end_semicolon];
            let dt = decl.trim();
            if dt.starts_with("struct") && !dt.contains('(') {
                if let Some(n) = declarator_name(dt) {
                    api.opaque.insert(n, file.to_string());
                }
            } else if let Some(n) = declarator_name(dt) {
                api.typedefs.insert(n, file.to_string());
            }
            rest = &after[end_semicolon + 1..];
        }
    }
    // functions: VRC_API ... name(...);
    let mut rest = code.as_str();
    while let Some(pos) = rest.find("VRC_API") {
        let after = &rest[pos + "VRC_API".len()..];
        let paren = match after.find('(') {
            Some(p) => p,
            None => break,
        };
        let before = after[..paren].trim_end();
        let name: String = before.chars().rev().take_while(|&c| is_ident_char(c)).collect();
        let name: String = name.chars().rev().collect();
        if name.starts_with("vrc_") {
            api.functions.insert(name, file.to_string());
        }
        rest = &after[paren..];
    }
}

// ---------------------------------------------------------------------------
// The Rust side: items of src/bindings.rs.

#[derive(Default)]
struct RustApi {
    consts: BTreeMap<String, String>,
    types: BTreeMap<String, String>,
    /// struct -> fields (name, type); None for opaque structs
    structs: BTreeMap<String, Option<Vec<(String, String)>>>,
    /// fn -> (args types, return type)
    functions: BTreeMap<String, (Vec<String>, String)>,
}

fn strip_rust_comments(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(p) => &l[..p],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Splits at top-level commas (outside <>, (), []).
fn split_top(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut cur = String::new();
    let mut prev = ' ';
    for ch in s.chars() {
        match ch {
            '<' | '(' | '[' => depth += 1,
            '>' if prev != '-' => depth -= 1,
            ')' | ']' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            out.push(cur.trim().to_string());
            cur.clear();
        } else {
            cur.push(ch);
        }
        prev = ch;
    }
    if !cur.trim().is_empty() {
        out.push(cur.trim().to_string());
    }
    out
}

fn parse_rust(raw: &str) -> RustApi {
    let text = strip_rust_comments(raw);
    let mut api = RustApi::default();
    let mut rest = text.as_str();
    while let Some(pos) = rest.find("pub ") {
        let after = &rest[pos + 4..];
        let word: String = after.chars().take_while(|&c| is_ident_char(c)).collect();
        let body = &after[word.len()..];
        match word.as_str() {
            "const" | "type" => {
                let semi = body.find(';').unwrap_or(body.len());
                let item = &body[..semi];
                let name: String = item.trim_start().chars().take_while(|&c| is_ident_char(c)).collect();
                if word == "const" {
                    let value = item.split('=').nth(1).unwrap_or("").trim().to_string();
                    api.consts.insert(name, value);
                } else {
                    let ty =
                        item.split_once('=').map_or("", |(_, t)| t).split_whitespace().collect::<Vec<_>>().join(" ");
                    api.types.insert(name, ty);
                }
                rest = &body[semi..];
            }
            "struct" => {
                let name: String = body.trim_start().chars().take_while(|&c| is_ident_char(c)).collect();
                let open = body.find('{').unwrap_or(0);
                let close = matching(body, open, '{', '}').unwrap_or(body.len() - 1);
                let inner = &body[open + 1..close];
                let mut fields = Vec::new();
                let mut opaque = false;
                for f in split_top(inner) {
                    let f = f.trim();
                    let f = f.strip_prefix("pub ").unwrap_or(f);
                    let mut kv = f.splitn(2, ':');
                    let fname = kv.next().unwrap_or("").trim().to_string();
                    let fty = kv.next().unwrap_or("").split_whitespace().collect::<Vec<_>>().join(" ");
                    if fname.starts_with('_') {
                        opaque = true;
                    } else if !fname.is_empty() {
                        fields.push((fname, fty));
                    }
                }
                api.structs.insert(name, if opaque { None } else { Some(fields) });
                rest = &body[close + 1..];
            }
            "fn" => {
                let semi = body.find(';').unwrap_or(body.len());
                let item = &body[..semi];
                let name: String = item.trim_start().chars().take_while(|&c| is_ident_char(c)).collect();
                let open = item.find('(').unwrap_or(0);
                let close = matching(item, open, '(', ')').unwrap_or(item.len() - 1);
                let args = split_top(&item[open + 1..close])
                    .into_iter()
                    .map(|a| a.split_once(':').map_or("", |(_, t)| t).split_whitespace().collect::<Vec<_>>().join(" "))
                    .collect();
                let ret = item[close + 1..]
                    .trim()
                    .strip_prefix("->")
                    .unwrap_or("()")
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" ");
                api.functions.insert(name, (args, ret));
                rest = &body[semi..];
            }
            _ => rest = body,
        }
    }
    api
}

/// A C declaration of `name` with the type translated from Rust `ty`.
fn c_decl(ty: &str, name: &str, is_const: bool) -> Result<String, String> {
    let ty = ty.trim();
    let cq = if is_const { "const " } else { "" };
    if let Some(inner) = ty.strip_prefix("*const ") {
        return c_decl(inner, &format!("*{}{}", cq, name), true);
    }
    if let Some(inner) = ty.strip_prefix("*mut ") {
        return c_decl(inner, &format!("*{}{}", cq, name), false);
    }
    let wrap = |n: &str| if n.starts_with('*') { format!("({})", n) } else { n.to_string() };
    if ty.starts_with('[') && ty.ends_with(']') {
        let inner = &ty[1..ty.len() - 1];
        let semi = inner.rfind(';').ok_or_else(|| format!("bad array type {}", ty))?;
        let n = inner[semi + 1..].trim();
        return c_decl(&inner[..semi], &format!("{}[{}]", wrap(name), n), is_const);
    }
    for opt in ["::std::option::Option<", "std::option::Option<", "Option<", "::core::option::Option<"] {
        if let Some(inner) = ty.strip_prefix(opt) {
            return c_decl(inner.strip_suffix('>').unwrap_or(inner), name, is_const);
        }
    }
    for pre in ["unsafe extern \"C\" fn", "extern \"C\" fn"] {
        if let Some(sig) = ty.strip_prefix(pre) {
            let sig = sig.trim_start();
            let close = matching(sig, 0, '(', ')').ok_or_else(|| format!("bad fn type {}", ty))?;
            let mut args = Vec::new();
            for a in split_top(&sig[1..close]) {
                let aty = match a.find(':') {
                    Some(p) => a[p + 1..].trim().to_string(),
                    None => a,
                };
                args.push(c_decl(&aty, "", false)?);
            }
            let ret = sig[close + 1..].trim().strip_prefix("->").unwrap_or("()").trim().to_string();
            let args = if args.is_empty() { "void".to_string() } else { args.join(", ") };
            return c_decl(&ret, &format!("(*{})({})", name, args), false);
        }
    }
    let base = match ty {
        "()" => "void",
        "i8" => "int8_t",
        "u8" => "uint8_t",
        "i16" => "int16_t",
        "u16" => "uint16_t",
        "i32" => "int32_t",
        "u32" => "uint32_t",
        "i64" => "int64_t",
        "u64" => "uint64_t",
        "usize" => "size_t",
        "isize" => "ptrdiff_t",
        "f32" => "float",
        "f64" => "double",
        "c_char" => "char",
        "c_schar" => "signed char",
        "c_uchar" => "unsigned char",
        "c_int" => "int",
        "c_uint" => "unsigned int",
        "c_long" => "long",
        "c_ulong" => "unsigned long",
        "c_void" => "void",
        t if t.starts_with("vrc_") && t.chars().all(is_ident_char) => t,
        t => return Err(format!("no C translation for the Rust type `{}`", t)),
    };
    Ok(format!("{}{} {}", cq, base, name).trim_end().to_string())
}

const VERSION_CONSTS: &[&str] = &[
    "VRC_VERSION_MAJOR",
    "VRC_VERSION_MINOR",
    "VRC_VERSION_PATCH",
    "VRC_VERSION_STRING",
    "VRC_ABI_VERSION",
    "VRC_VERSION_NUMBER",
];

fn write_version_rs(c: &CApi, out_dir: &Path) -> [u32; 3] {
    let get = |n: &str| c.consts.get(n).map(|(_, v)| v.trim().to_string());
    let num = |n: &str, d: u32| get(n).and_then(|v| v.parse::<u32>().ok()).unwrap_or(d);
    let crate_v = parse_version(&env::var("CARGO_PKG_VERSION").unwrap_or_default());
    let v = [
        num("VRC_VERSION_MAJOR", crate_v[0]),
        num("VRC_VERSION_MINOR", crate_v[1]),
        num("VRC_VERSION_PATCH", crate_v[2]),
    ];
    let s = get("VRC_VERSION_STRING")
        .map(|s| s.trim_matches('"').to_string())
        .unwrap_or_else(|| format!("{}.{}.{}", v[0], v[1], v[2]));
    let abi = num("VRC_ABI_VERSION", 0);
    let mut out = String::new();
    let _ = writeln!(out, "// Generated by build.rs from the vrc/version.h compiled against.");
    let _ = writeln!(out, "pub const VRC_VERSION_MAJOR: u32 = {};", v[0]);
    let _ = writeln!(out, "pub const VRC_VERSION_MINOR: u32 = {};", v[1]);
    let _ = writeln!(out, "pub const VRC_VERSION_PATCH: u32 = {};", v[2]);
    let _ = writeln!(out, "pub const VRC_VERSION_STRING: &[u8; {}] = b\"{}\\0\";", s.len() + 1, s);
    let _ = writeln!(out, "pub const VRC_ABI_VERSION: u32 = {};", abi);
    let _ = writeln!(out, "pub const VRC_VERSION_NUMBER: u32 = {};", v[0] * 10000 + v[1] * 100 + v[2]);
    fs::write(out_dir.join("version.rs"), out).expect("write version.rs");
    v
}

fn rust_str(s: &str) -> String {
    format!("{:?}", s)
}

fn c_str(s: &str) -> String {
    let mut o = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// printf-safe (no `%`) Rust text inside a C string literal.
fn c_print(line: &str) -> String {
    format!("    fputs({}, stdout);\n", c_str(&format!("{}\n", line)))
}

fn generate_checks(c: &CApi, rust: &RustApi, have_headers: bool, include_dirs: &[PathBuf], out_dir: &Path) -> String {
    let mut problems: Vec<String> = Vec::new();
    if !have_headers {
        problems.push(
            "no vrc headers found (vrc/vrc.h): set VRC_INCLUDE_DIR to the folder holding vrc/, or build in the source tree"
                .to_string(),
        );
    }
    // Coverage, both ways.
    for (f, h) in &c.functions {
        if !rust.functions.contains_key(f) {
            problems.push(format!("function {} (vrc/{}) is not declared in src/bindings.rs", f, h));
        }
    }
    for f in rust.functions.keys() {
        if have_headers && !c.functions.contains_key(f) {
            problems.push(format!("src/bindings.rs declares function {}, which no header declares", f));
        }
    }
    for (s, (h, fields)) in &c.structs {
        match rust.structs.get(s) {
            None => problems.push(format!("struct {} (vrc/{}) is not declared in src/bindings.rs", s, h)),
            Some(None) => {
                problems.push(format!("struct {} (vrc/{}) has fields, but src/bindings.rs declares it opaque", s, h))
            }
            Some(Some(rf)) => {
                let rnames: Vec<&str> = rf.iter().map(|(n, _)| n.as_str()).collect();
                let cnames: Vec<&str> = fields.iter().map(|n| n.as_str()).collect();
                let rnames_c: Vec<String> = rnames.iter().map(|n| n.trim_end_matches('_').to_string()).collect();
                let cn: Vec<String> = cnames.iter().map(|n| n.to_string()).collect();
                if rnames_c != cn {
                    problems.push(format!("struct {}: the fields differ: C {:?}, Rust {:?}", s, cnames, rnames));
                }
            }
        }
    }
    for (s, h) in &c.opaque {
        if !c.structs.contains_key(s) && !rust.structs.contains_key(s) {
            problems.push(format!("opaque type {} (vrc/{}) is not declared in src/bindings.rs", s, h));
        }
    }
    for s in rust.structs.keys() {
        if have_headers && !c.structs.contains_key(s) && !c.opaque.contains_key(s) {
            problems.push(format!("src/bindings.rs declares struct {}, which no header declares", s));
        }
    }
    for (t, h) in &c.typedefs {
        if !rust.types.contains_key(t) {
            problems.push(format!("typedef {} (vrc/{}) is not declared in src/bindings.rs", t, h));
        }
    }
    for (k, (h, _)) in &c.consts {
        if !rust.consts.contains_key(k) {
            problems.push(format!("constant {} (vrc/{}) is not declared in src/bindings.rs", k, h));
        }
    }
    for k in rust.consts.keys() {
        if have_headers && !c.consts.contains_key(k) {
            problems.push(format!("src/bindings.rs declares constant {}, which no header declares", k));
        }
    }

    // The C program.
    let mut prog = String::new();
    prog.push_str("/* Generated by vrc-sys/build.rs: compiles only if src/bindings.rs has the headers' types. */\n");
    prog.push_str("#include <stdio.h>\n#include <stddef.h>\n#include <stdint.h>\n");
    let mut header_names: Vec<&String> = c
        .functions
        .values()
        .chain(c.structs.values().map(|(h, _)| h))
        .chain(c.consts.values().map(|(h, _)| h))
        .chain(c.typedefs.values())
        .collect();
    header_names.sort();
    header_names.dedup();
    for h in &header_names {
        let _ = writeln!(prog, "#include \"vrc/{}\"", h);
    }
    let mut typecheck = String::from("static void check_types(void)\n{\n");
    let mut type_errors: Vec<String> = Vec::new();
    for (s, (_, cfields)) in &c.structs {
        let rf = match rust.structs.get(s) {
            Some(Some(rf)) => rf,
            _ => continue,
        };
        let _ = writeln!(prog, "struct vrcsys_align_{} {{ char c; {} t; }};", s, s);
        let _ = writeln!(typecheck, "    {{\n        static {} s;", s);
        for (rn, rty) in rf {
            let cn = rn.trim_end_matches('_');
            if !cfields.iter().any(|f| f == cn) {
                continue;
            }
            match c_decl(rty, &format!("*p_{}", cn), false) {
                Ok(d) => {
                    let _ = writeln!(typecheck, "        {} = &s.{};\n        (void)p_{};", d, cn, cn);
                }
                Err(e) => type_errors.push(format!("{}.{}: {}", s, rn, e)),
            }
        }
        typecheck.push_str("    }\n");
    }
    for (f, (args, ret)) in &rust.functions {
        if !c.functions.contains_key(f) {
            continue;
        }
        let mut cargs = Vec::new();
        let mut ok = true;
        for a in args {
            match c_decl(a, "", false) {
                Ok(d) => cargs.push(d),
                Err(e) => {
                    type_errors.push(format!("{}: {}", f, e));
                    ok = false;
                }
            }
        }
        if !ok {
            continue;
        }
        let cargs = if cargs.is_empty() { "void".to_string() } else { cargs.join(", ") };
        match c_decl(ret, &format!("(*p_{})({})", f, cargs), false) {
            Ok(d) => {
                let _ = writeln!(
                    typecheck,
                    "#ifdef VRCSYS_CHECK_FUNCTIONS\n    {{\n        {} = {};\n        (void)p_{};\n    }}\n#endif",
                    d, f, f
                );
            }
            Err(e) => type_errors.push(format!("{}: {}", f, e)),
        }
    }
    for (t, rty) in &rust.types {
        if !c.typedefs.contains_key(t) && t != "vrc_result" {
            continue;
        }
        match c_decl(rty, "*p", false) {
            Ok(d) => {
                let _ = writeln!(
                    typecheck,
                    "    {{\n        static {} v;\n        {} = &v;\n        (void)p;\n    }}",
                    t, d
                );
            }
            Err(e) => type_errors.push(format!("type {}: {}", t, e)),
        }
    }
    typecheck.push_str("}\n");
    prog.push_str(&typecheck);
    for e in &type_errors {
        problems.push(format!("src/bindings.rs: {}", e));
    }

    // main(): prints the Rust tests.
    prog.push_str("int main(void)\n{\n    check_types();\n");
    for (s, (_, cfields)) in &c.structs {
        let rf = match rust.structs.get(s) {
            Some(Some(rf)) => rf,
            _ => continue,
        };
        prog.push_str(&c_print("#[test]"));
        prog.push_str(&c_print(&format!("fn layout_{}() {{", s)));
        let _ = writeln!(
            prog,
            "    printf(\"    check_size!({}, %lu, %lu);\\n\", (unsigned long)sizeof({}), (unsigned long)offsetof(struct vrcsys_align_{}, t));",
            s, s, s
        );
        for (rn, _) in rf {
            let cn = rn.trim_end_matches('_');
            if !cfields.iter().any(|f| f == cn) {
                continue;
            }
            let _ = writeln!(
                prog,
                "    printf(\"    check_field!({}, {}, %lu, %lu);\\n\", (unsigned long)offsetof({}, {}), (unsigned long)sizeof((({} *)0)->{}));",
                s, rn, s, cn, s, cn
            );
        }
        prog.push_str(&c_print("}"));
    }
    prog.push_str(&c_print("#[test]"));
    prog.push_str(&c_print("fn constants() {"));
    for (k, (_, v)) in &c.consts {
        if !rust.consts.contains_key(k) {
            continue;
        }
        if v.trim_start().starts_with('"') {
            let _ = writeln!(prog, "    printf(\"    check_str!({}, \\\"%s\\\");\\n\", {});", k, k);
        } else {
            let _ = writeln!(prog, "    printf(\"    check_const!({}, %lldi128);\\n\", (long long)({}));", k, k);
        }
    }
    for e in &c.enums {
        if rust.types.contains_key(e) {
            let _ =
                writeln!(prog, "    printf(\"    check_type_size!({}, %lu);\\n\", (unsigned long)sizeof({}));", e, e);
        }
    }
    prog.push_str(&c_print("}"));
    prog.push_str("    return 0;\n}\n");

    let mut tests = String::new();
    let _ = writeln!(tests, "// Generated by vrc-sys/build.rs; included by tests/layout.rs.");
    // The C compile and run.
    let host = env::var("HOST").unwrap_or_default();
    let target = env::var("TARGET").unwrap_or_default();
    if have_headers {
        let src = out_dir.join("vrcsys_layout.c");
        let exe = out_dir.join(if target.contains("windows") { "vrcsys_layout.exe" } else { "vrcsys_layout" });
        fs::write(&src, &prog).expect("write vrcsys_layout.c");
        let (cc, cc_args) = c_compiler();
        let command = |extra: &[&str], output: &Path| {
            let mut cmd = Command::new(&cc);
            cmd.args(&cc_args).args([
                "-std=c99",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-Wno-unused-variable",
                "-Wno-unused-function",
            ]);
            for d in include_dirs {
                cmd.arg(format!("-I{}", d.display()));
            }
            cmd.args(extra).arg(&src).arg("-o").arg(output);
            cmd
        };
        // First the function types (compiled, not linked: no libvrc needed),
        // then the program that prints the layout.
        let obj = out_dir.join("vrcsys_functions.o");
        let functions = command(&["-DVRCSYS_CHECK_FUNCTIONS", "-c"], &obj).output();
        let result = match functions {
            Ok(o) if o.status.success() => command(&[], &exe).output(),
            other => other,
        };
        match result {
            Ok(o) if o.status.success() => {
                if host == target {
                    match Command::new(&exe).output() {
                        Ok(r) if r.status.success() => tests.push_str(&String::from_utf8_lossy(&r.stdout)),
                        other => problems.push(format!("running {} failed: {:?}", exe.display(), other)),
                    }
                } else {
                    println!("cargo:warning=vrc-sys: cross build: the layout tests (sizes, offsets, constants) are not generated");
                }
            }
            Ok(o) => problems.push(format!(
                "the generated C check {} does not compile against the headers: a type in src/bindings.rs differs from C:\n{}",
                src.display(),
                String::from_utf8_lossy(&o.stderr)
            )),
            Err(e) => problems.push(format!("cannot run the C compiler `{}` for the layout check: {}", cc, e)),
        }
    }
    for p in &problems {
        println!("cargo:warning=vrc-sys: {}", p.lines().next().unwrap_or(""));
    }
    tests.push_str("#[test]\nfn bindings_match_headers() {\n    let problems: &[&str] = &[\n");
    for p in &problems {
        let _ = writeln!(tests, "        {},", rust_str(p));
    }
    tests.push_str("    ];\n    assert!(problems.is_empty(), \"src/bindings.rs and the vrc headers differ:\\n{}\", problems.join(\"\\n\"));\n}\n");
    tests.push_str("#[test]\nfn functions_are_exported() {\n    let functions: &[(&str, usize)] = &[\n");
    for f in rust.functions.keys() {
        let _ = writeln!(tests, "        ({}, {} as *const () as usize),", rust_str(f), f);
    }
    let _ = writeln!(tests, "    ];\n    assert_eq!(functions.len(), {});", rust.functions.len());
    tests
        .push_str("    for (name, address) in functions {\n        assert_ne!(*address, 0, \"{}\", name);\n    }\n}\n");
    tests
}
