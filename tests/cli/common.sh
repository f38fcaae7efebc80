# What the command-line tests share (sourced after they set `saga` and `work`).

fail() { echo "FAIL: $*" >&2; exit 1; }

# refused EXPECTED ARGS...: saga ARGS must end with a non-zero exit below 124 (no signal, no
# timeout), EXPECTED in its stderr, and no raw error (no backtrace, no "unexpected error").
refused() {
  local expected=$1
  shift
  timeout 60 "$saga" "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  [ $rc -ne 0 ] || fail "saga $* should have failed; it printed: $(head -c 400 "$work/out")"
  [ $rc -lt 124 ] || fail "saga $* ended by a signal or timeout (exit $rc): $(tail -c 400 "$work/err")"
  grep -qF -- "$expected" "$work/err" || fail "saga $*: expected '$expected' in: $(tail -c 600 "$work/err")"
  if grep -qE "unexpected error|Exception raised from|frame #" "$work/err"; then
    fail "saga $*: a raw error: $(tail -c 600 "$work/err")"
  fi
}
