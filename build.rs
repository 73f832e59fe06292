//! Passes the Ipopt version that `ipopt-sys` found to the binary, for `dcm-plan --version`.

fn main() {
    let version = std::env::var("DEP_IPOPT_VERSION").unwrap_or_else(|_| "unknown".into());
    println!("cargo::rustc-env=DCM_PLAN_IPOPT_VERSION={version}");
    println!("cargo::rerun-if-env-changed=DEP_IPOPT_VERSION");
}
