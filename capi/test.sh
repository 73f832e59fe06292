#!/usr/bin/env bash
# The C/C++ suite: installs the C ABI to a temporary prefix, builds the C++ example with
# CMake (find_package) and with pkg-config (shared and static), runs each, moves the prefix
# and builds again (relocatable packages), and runs the example under valgrind's memcheck
# (no invalid access, no leak); the CSV the C API writes is the command's, byte for byte. Ends
# with one line "C/C++: N passed, M failed".
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
plan="$root/examples/plans/paper_stairs.yaml"
passed=0
failed=0
check() {
  local name="$1"
  shift
  if "$@" >"$work/log" 2>&1; then
    passed=$((passed + 1))
    echo "C/C++ $name ... ok"
  else
    failed=$((failed + 1))
    echo "C/C++ $name ... FAILED"
    tail -n 30 "$work/log"
  fi
}
build_cmake() { # PREFIX BUILD
  cmake -S "$root/examples/cpp" -B "$2" -DCMAKE_PREFIX_PATH="$1" && cmake --build "$2"
}
build_pkg_config() { # PREFIX OUTPUT [--static]
  local pc="$1/lib/pkgconfig"
  if [ "${3:-}" = "--static" ]; then
    g++ -std=c++17 -Wall -Wextra -Werror "$root/examples/cpp/replan_loop.cpp" -o "$2" \
      $(PKG_CONFIG_PATH="$pc" pkg-config --cflags dcm-planner) \
      -Wl,-Bstatic -ldcm_planner -Wl,-Bdynamic \
      $(PKG_CONFIG_PATH="$pc" pkg-config --static --libs dcm-planner | sed 's/ -ldcm_planner//')
    ! ldd "$2" | grep -q libdcm_planner
  else
    g++ -std=c++17 -Wall -Wextra -Werror "$root/examples/cpp/replan_loop.cpp" -o "$2" \
      $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs dcm-planner)
  fi
}
check "install" bash "$root/capi/install.sh" "$work/prefix"
check "CMake build" build_cmake "$work/prefix" "$work/build"
check "CMake example runs" "$work/build/replan_loop" "$plan" "$work/c.csv" "$work/c_feet.csv"
same_as_the_command() {
  cargo build --release --locked -q -p dcm-plan --manifest-path "$root/Cargo.toml" &&
    "${CARGO_TARGET_DIR:-$root/target}/release/dcm-plan" plan "$plan" -o "$work/cli.csv" -q &&
    cmp "$work/c.csv" "$work/cli.csv"
}
check "the C API's CSV is the command's, byte for byte" same_as_the_command
# The feet through dcm_trajectory_foot, at 1 kHz, are the command's `--feet --rate 1000`: the
# same header, the same numbers (the example prints 17 digits, the command the shortest text).
same_feet_as_the_command() {
  "${CARGO_TARGET_DIR:-$root/target}/release/dcm-plan" plan "$plan" --feet "$work/cli_feet.csv" \
    --rate 1000 -q &&
    awk -F, 'NR == FNR { row[FNR] = $0; n = FNR; next }
      FNR == 1 { second = 1; if ($0 != row[1]) { print "headers differ"; exit 1 } next }
      { if (split(row[FNR], a, ",") != NF) { print "row " FNR ": cells differ"; exit 1 }
        for (i = 1; i <= NF; i++) if (a[i] + 0 != $i + 0) { print "row " FNR " cell " i ": " a[i] " vs " $i; exit 1 } }
      END { if (!second) { print "one file is empty"; exit 1 } if (FNR != n) { print n " rows vs " FNR; exit 1 } }' "$work/c_feet.csv" "$work/cli_feet.csv"
}
check "the C API's feet are the command's" same_feet_as_the_command
check "pkg-config build" build_pkg_config "$work/prefix" "$work/shared"
check "pkg-config example runs" "$work/shared" "$plan"
check "static build" build_pkg_config "$work/prefix" "$work/static" --static
check "static example runs" "$work/static" "$plan"
mv "$work/prefix" "$work/moved"
check "relocated CMake build" build_cmake "$work/moved" "$work/build2"
check "relocated example runs" "$work/build2/replan_loop" "$plan"
check "valgrind memcheck" valgrind --error-exitcode=9 --leak-check=full \
  --errors-for-leak-kinds=definite,indirect "$work/build2/replan_loop" "$plan"
echo "C/C++: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
