# Sourced by the command-line tests: the check that a murk command refused
# its input as murk refuses bad input.
#   check_refusal NAME WANT CODE STDERR_FILE OUT_PATH
# passes (counting in $passed, $failures) when the exit CODE is 2, STDERR_FILE
# holds exactly one line, containing WANT, and nothing named OUT_PATH* exists.
check_refusal() {
  local name="$1" want="$2" code="$3" stderr="$4" out="$5" lines
  lines=$(wc -l < "$stderr")
  if [ "$code" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$want" "$stderr" || compgen -G "$out*" >/dev/null; then
    echo "FAIL $name: exit $code, $lines stderr lines, wanted '$want':"; cat "$stderr"
    failures=$((failures + 1))
  else
    echo "ok   $name: $(cat "$stderr")"; passed=$((passed + 1))
  fi
}
