# Shared by the shell suites (source it): counts checks and prints the closing summary line.
#   check NAME COMMAND...   passes when COMMAND succeeds
#   finish                  prints "N passed, N failed"; returns non-zero when any failed
passed=0
failed=0
check() {
  local name=$1
  shift
  if "$@"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name"
  fi
}
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}
