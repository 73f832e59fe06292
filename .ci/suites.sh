# Sourced by .ci/run and .ci/selftest. `run_suites NAME COMMAND [NAME COMMAND]...` runs every
# suite (each COMMAND with bash -c, all of them even after one fails), then prints each
# suite's time and a closing total over their tally lines (cargo's `test result:` lines and
# the "C/C++: N passed, M failed" and "Python: N passed, M failed" lines). It returns 0 only
# when every suite exited 0 and the total counts no failure.
run_suites() {
  local log status=0 times="" name start code
  log=$(mktemp)
  while [ "$#" -ge 2 ]; do
    name="$1"
    start=$SECONDS
    # In a condition, so that a failing suite does not end a caller running under `set -e`.
    if bash -c "$2" 2>&1 | tee -a "$log"; then code=0; else code=$?; fi
    times="$times, $name $((SECONDS - start)) s"
    if [ "$code" -ne 0 ]; then
      echo "ci: the $name suite failed (exit $code)"
      status=1
    fi
    shift 2
  done
  echo "times: ${times#, }"
  awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed;/) p += $i; if ($(i+1) ~ /^failed;/) f += $i } }
       /^(C\/C\+\+|Python): [0-9]+ passed, [0-9]+ failed$/ { p += $2; f += $4 }
       END { printf "total: %d passed, %d failed\n", p, f; exit (f > 0) }' "$log" || status=1
  rm -f "$log"
  return "$status"
}
