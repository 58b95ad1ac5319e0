#!/usr/bin/env bash
# The field binary does not carry the simulator (shared/docs/architecture.md:
# "a field computer's binaries do not link the simulator"): nothing in
# murk_ros's shared-library closure is MuJoCo or OSMesa.  (The folder
# libraries' include views already make an #include of sim/ in drivers/
# fail to compile; this checks the link.)  And murk_ros --help answers
# without a ROS master, as every murk command does.
#   field_binary_test.sh MURK_ROS
set -u
found="$(ldd "$1" | grep -i -E 'libmujoco|libOSMesa')"
if [ -n "$found" ]; then echo "FAIL $1 links the simulator:"; echo "$found"; exit 1; fi
echo "ok   $(basename "$1"): $(ldd "$1" | wc -l) shared libraries, none of them MuJoCo or OSMesa"
# --help answers without a ROS master (exit 0, usage on stdout); an unknown
# option is bad input (exit 2, one line naming it).
out="$(timeout 5 "$1" --help)"; rc=$?
if [ $rc -ne 0 ] || [[ "$out" != usage:\ murk_ros* ]]; then echo "FAIL murk_ros --help: exit $rc, '$out'"; exit 1; fi
err="$(timeout 5 "$1" --bogus 2>&1 >/dev/null)"; rc=$?
if [ $rc -ne 2 ] || [ "$err" != "murk_ros: --bogus: unknown option (murk_ros --help)" ]; then
  echo "FAIL murk_ros --bogus: exit $rc, '$err'"; exit 1
fi
echo "ok   murk_ros --help: exit 0 without a master; an unknown option: exit 2"
