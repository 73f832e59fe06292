//! Gives the shared library its soname, so that programs linked against it record
//! `libdcm_planner.so` (found through their rpath or the loader's path), not a build path.
fn main() {
    println!("cargo::rustc-cdylib-link-arg=-Wl,-soname,libdcm_planner.so");
}
