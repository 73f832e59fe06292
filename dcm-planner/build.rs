//! Compiles `src/ipopt/application.cpp` (Ipopt's C interface with the options registry kept
//! per thread; the file says why) against the system Ipopt's C++ headers, which ipopt-sys
//! found with pkg-config.

fn main() {
    println!("cargo::rerun-if-changed=src/ipopt/application.cpp");
    println!("cargo::rerun-if-changed=src/ipopt/ipopt311_linear_solver.hpp");
    let mut build = cc::Build::new();
    build
        .cpp(true)
        .std("c++11")
        .file("src/ipopt/application.cpp");
    if let Some(include) = std::env::var_os("DEP_IPOPT_INCLUDE") {
        for dir in std::env::split_paths(&include) {
            build.include(dir);
        }
    }
    for define in std::env::var("DEP_IPOPT_DEFINES")
        .unwrap_or_default()
        .split(',')
        .filter(|d| !d.is_empty())
    {
        match define.split_once('=') {
            Some((name, value)) => build.define(name, value),
            None => build.define(define, None),
        };
    }
    // Ipopt's headers are not ours to clean up.
    build.flag_if_supported("-Wno-unused-parameter");
    if let Err(e) = build.try_compile("dcm_ipopt_application") {
        let hint = "apt-get install g++ coinor-libipopt-dev";
        eprintln!(
            "\nerror: dcm-planner: could not compile src/ipopt/application.cpp against Ipopt's C++ headers: {e}\n\
             On Debian or Ubuntu, install a C++ compiler and Ipopt's headers with:\n\n    {hint}\n"
        );
        println!(
            "cargo::error=dcm-planner: could not compile src/ipopt/application.cpp ({e}); install a C++ compiler and Ipopt's headers with `{hint}`"
        );
        std::process::exit(1);
    }
}
