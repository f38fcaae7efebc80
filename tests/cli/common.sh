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

# resume_until_done ARGS...: saga ARGS (a run under a budget, with --resume) again and again until
# it exits 0, at most 10 times; an exit code other than 0 and 75 (stopped by the budget) fails.
resume_until_done() {
  local rc
  for _ in $(seq 1 10); do
    rc=0
    "$saga" "$@" > /dev/null 2> "$work/err" || rc=$?
    [ "$rc" -eq 0 ] && return 0
    [ "$rc" -eq 75 ] || fail "saga $*: exit code $rc: $(cat "$work/err")"
  done
  fail "saga $*: not done after 10 runs"
}
