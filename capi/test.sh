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
# The installed libraries carry no debug information (a release build's would be ~100 MB).
stripped() { ! readelf -S "$work/prefix/lib/libdcm_planner.so" | grep -q '\.debug_' &&
  ! readelf -S "$work/prefix/lib/libdcm_planner.a" 2>/dev/null | grep -q '\.debug_'; }
check "installed libraries stripped" stripped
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
build_hpp_test() { # PREFIX OUTPUT
  local pc="$1/lib/pkgconfig"
  g++ -std=c++17 -Wall -Wextra -Werror "$root/capi/tests/hpp_errors.cpp" -o "$2" \
    $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs dcm-planner)
}
# The README's C++ example, as printed there, builds and runs from the repository's root.
build_readme_example() { # PREFIX OUTPUT
  local pc="$1/lib/pkgconfig"
  sed -n '/^```cpp$/,/^```$/p' "$root/README.md" | sed '1d;$d' >"$work/readme_example.cpp" &&
    [ -s "$work/readme_example.cpp" ] &&
    g++ -std=c++17 -Wall -Wextra -Werror "$work/readme_example.cpp" -o "$2" \
      $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs dcm-planner)
}
check "README's C++ example builds" build_readme_example "$work/prefix" "$work/readme_example"
check "README's C++ example runs" bash -c "cd '$root' && '$work/readme_example' | grep -q '^DCM '"
check "C++ header builds" build_hpp_test "$work/prefix" "$work/hpp_errors"
check "C++ header: errors carry their code and message" "$work/hpp_errors" "$plan"
check "C++ header: valgrind memcheck" valgrind --error-exitcode=9 --leak-check=full \
  --errors-for-leak-kinds=definite,indirect "$work/hpp_errors" "$plan"
mv "$work/prefix" "$work/moved"
check "relocated CMake build" build_cmake "$work/moved" "$work/build2"
check "relocated example runs" "$work/build2/replan_loop" "$plan"
check "valgrind memcheck" valgrind --error-exitcode=9 --leak-check=full \
  --errors-for-leak-kinds=definite,indirect "$work/build2/replan_loop" "$plan"
null_out_pointers() { # PREFIX OUTPUT
  local pc="$1/lib/pkgconfig"
  gcc -std=c11 -Wall -Wextra -Werror "$root/capi/tests/null_out_pointers.c" -o "$2" \
    $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs dcm-planner) &&
    valgrind --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite,indirect \
      "$2" "$plan"
}
check "a plan for a NULL out-pointer is refused and leaks nothing (valgrind)" \
  null_out_pointers "$work/moved" "$work/null_out"
# A replanning thread and a sampling thread on one replanner (10 000 samples of copies), and
# the new codes and figures, from C: no data race under helgrind, no leak under memcheck.
build_threads() { # PREFIX OUTPUT
  local pc="$1/lib/pkgconfig"
  gcc -std=c11 -Wall -Wextra -Werror "$root/capi/tests/threads.c" -o "$2" \
    $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs dcm-planner) -lpthread -lm
}
check "C threads: builds" build_threads "$work/moved" "$work/threads"
check "C threads: a sampling and a replanning thread, each code" "$work/threads" "$plan"
check "C threads: helgrind (no data race)" valgrind --tool=helgrind --error-exitcode=9 \
  "$work/threads" "$plan"
check "C threads: valgrind memcheck" valgrind --error-exitcode=9 --leak-check=full \
  --errors-for-leak-kinds=definite,indirect "$work/threads" "$plan"
# The C library is built from the planner alone: not the command's crate, its flags, plot
# or allocator (which would replace the host's malloc).
not_the_command() {
  local tree
  tree="$(cargo tree --locked -e normal --prefix none --format '{p}' -p dcm-planner-c \
    --manifest-path "$root/Cargo.toml")" || return 1
  ! printf '%s\n' "$tree" | awk '{print $1}' | grep -xE 'dcm-plan|clap|plotters|mimalloc'
}
check "the C library does not link the command (cargo tree)" not_the_command
echo "C/C++: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
