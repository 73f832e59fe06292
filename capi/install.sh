#!/usr/bin/env bash
# Builds the C ABI (release) and installs it under PREFIX:
#   PREFIX/include/dcm_planner.h
#   PREFIX/lib/libdcm_planner.so, libdcm_planner.a
#   PREFIX/lib/pkgconfig/dcm-planner.pc
#   PREFIX/lib/cmake/dcm_planner/dcm_plannerConfig.cmake (+ ConfigVersion)
# The pkg-config and CMake files find their prefix from where they are: the tree may move.
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: bash capi/install.sh PREFIX" >&2
  exit 2
fi
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
mkdir -p "$1"
prefix="$(cd "$1" && pwd)"
version="$(sed -n 's/^version = "\(.*\)"/\1/p' "$root/Cargo.toml" | head -1)"

cargo build --release --locked -p dcm-planner-c --manifest-path "$root/Cargo.toml"
target="${CARGO_TARGET_DIR:-$root/target}/release"

install -d "$prefix/include" "$prefix/lib/pkgconfig" "$prefix/lib/cmake/dcm_planner"
install -m 644 "$here/include/dcm_planner.h" "$prefix/include/"
# Installed stripped of debug information (release builds carry it for profiling: 86 MB of
# archive and 29 MB of shared library otherwise); `strip -g` keeps every symbol a link needs.
install -m 755 "$target/libdcm_planner.so" "$prefix/lib/"
install -m 644 "$target/libdcm_planner.a" "$prefix/lib/"
strip --strip-unneeded "$prefix/lib/libdcm_planner.so"
strip -g "$prefix/lib/libdcm_planner.a"

# What a static link needs besides the archive: Ipopt (libipopt itself, which carries its own
# MUMPS, LAPACK and BLAS) and the C++ and system libraries.
ipopt_libs="-L$(pkg-config --variable=libdir ipopt) -lipopt"
sed -e "s|@VERSION@|$version|" -e "s|@IPOPT_LIBS@|$ipopt_libs|" \
  "$here/dcm-planner.pc.in" > "$prefix/lib/pkgconfig/dcm-planner.pc"
sed -e "s|@IPOPT_LIBS@|$ipopt_libs|" \
  "$here/dcm_plannerConfig.cmake.in" > "$prefix/lib/cmake/dcm_planner/dcm_plannerConfig.cmake"
sed -e "s|@VERSION@|$version|" \
  "$here/dcm_plannerConfigVersion.cmake.in" > "$prefix/lib/cmake/dcm_planner/dcm_plannerConfigVersion.cmake"
echo "installed dcm_planner $version under $prefix"
