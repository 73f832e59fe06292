//! Finds the system Ipopt with pkg-config and generates bindings to its C interface.
//!
//! No logic beyond that: a missing Ipopt, pkg-config or libclang stops the build with one
//! message that names the Debian packages to install.

use std::env;
use std::path::PathBuf;
use std::process::exit;

const APT_HINT: &str =
    "apt-get install coinor-libipopt-dev pkg-config libclang-dev  (Debian 12: Ipopt 3.11)";

fn fail(what: &str) -> ! {
    eprintln!(
        "\nerror: ipopt-sys: {what}\n\
         On Debian or Ubuntu, install the missing system packages with:\n\n    {APT_HINT}\n"
    );
    println!("cargo::error=ipopt-sys: {what}; install them with `{APT_HINT}`");
    exit(1);
}

fn main() {
    println!("cargo::rerun-if-changed=wrapper.h");
    println!("cargo::rerun-if-env-changed=PKG_CONFIG_PATH");

    let pkg_config_bin = env::var("PKG_CONFIG").unwrap_or_else(|_| "pkg-config".into());
    if std::process::Command::new(pkg_config_bin)
        .arg("--version")
        .output()
        .is_err()
    {
        fail("pkg-config was not found");
    }
    // Link only libipopt itself: the shared library already carries its own dependencies
    // (MUMPS, LAPACK, BLAS), and linking those by name would need their -dev symlinks too.
    let lib = match pkg_config::Config::new()
        .cargo_metadata(false)
        .probe("ipopt")
    {
        Ok(lib) => lib,
        Err(e) => {
            eprintln!("pkg-config said: {e}");
            fail("Ipopt 3.11 was not found by pkg-config")
        }
    };
    // Only Ipopt 3.11.x has the interfaces used here: HSLLoader.h's MA27 slot and the C++
    // internals that dcm-planner's own C interface is written against (3.14 removed
    // HSLLoader.h and changed the C API; 3.12 and 3.13 are untested).
    if !lib.version.starts_with("3.11.") && lib.version != "3.11" {
        fail(&format!(
            "Ipopt {} was found, but only Ipopt 3.11.x is supported (the version Debian 12 \
             ships: its MA27 slot in HSLLoader.h and its C interface; 3.14 has neither)",
            lib.version
        ));
    }
    // Search only where libipopt itself is (the .pc file also lists the compiler's folders).
    let ipopt_dirs: Vec<_> = lib
        .link_paths
        .iter()
        .filter(|d| d.join("libipopt.so").exists())
        .collect();
    for dir in if ipopt_dirs.is_empty() {
        lib.link_paths.iter().collect()
    } else {
        ipopt_dirs
    } {
        println!("cargo::rustc-link-search=native={}", dir.display());
    }
    println!("cargo::rustc-link-lib=dylib=ipopt");
    // Exported to dependents as DEP_IPOPT_VERSION, DEP_IPOPT_INCLUDE (the header folders,
    // joined as PATH is) and DEP_IPOPT_DEFINES (`NAME` or `NAME=VALUE`, comma-separated):
    // what a dependent needs to compile against Ipopt's C++ headers.
    println!("cargo::metadata=version={}", lib.version);
    if let Ok(include) = env::join_paths(&lib.include_paths) {
        println!("cargo::metadata=include={}", include.to_string_lossy());
    }
    let defines: Vec<String> = lib
        .defines
        .iter()
        .map(|(name, value)| match value {
            Some(v) => format!("{name}={v}"),
            None => name.clone(),
        })
        .collect();
    println!("cargo::metadata=defines={}", defines.join(","));
    println!("cargo::rustc-env=IPOPT_SYS_VERSION={}", lib.version);

    // bindgen panics when it cannot load libclang: ask once, quietly, to fail with our
    // message instead of a backtrace.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let clang = std::panic::catch_unwind(bindgen::clang_version);
    std::panic::set_hook(default_hook);
    if clang.is_err() {
        fail("libclang (needed by bindgen) was not found");
    }
    let builder = bindgen::Builder::default()
        .header("wrapper.h")
        .clang_args(lib.include_paths.iter().map(|p| format!("-I{}", p.display())))
        .allowlist_function("CreateIpoptProblem|FreeIpoptProblem|AddIpopt.*Option|OpenIpoptOutputFile|SetIpoptProblemScaling|SetIntermediateCallback|IpoptSolve|LSL_setMA27|LSL_isMA27available")
        .allowlist_type("ApplicationReturnStatus|AlgorithmMode|Eval_.*_CB|Intermediate_CB|Number|Index|Int|Bool|IpoptProblem|UserDataPtr|ipfint|ma27[abci]d_t")
        // Constants, not Rust enums: a value Ipopt adds later must not be undefined behaviour.
        .constified_enum_module("ApplicationReturnStatus|AlgorithmMode")
        .layout_tests(false);
    let bindings = match builder.generate() {
        Ok(b) => b,
        Err(e) => fail(&format!(
            "could not generate bindings to IpStdCInterface.h and HSLLoader.h ({e}); are the Ipopt headers and libclang installed?"
        )),
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("bindings.rs"))
        .expect("OUT_DIR is writable");
}
