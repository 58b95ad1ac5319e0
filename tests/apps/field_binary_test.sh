#!/usr/bin/env bash
# The field binary does not carry the simulator (shared/docs/architecture.md:
# "a field computer's binaries do not link the simulator"): nothing in
# murk_ros's shared-library closure is MuJoCo or OSMesa.  (The folder
# libraries' include views already make an #include of sim/ in drivers/
# fail to compile; this checks the link.)
#   field_binary_test.sh MURK_ROS
set -u
found="$(ldd "$1" | grep -i -E 'libmujoco|libOSMesa')"
if [ -n "$found" ]; then echo "FAIL $1 links the simulator:"; echo "$found"; exit 1; fi
echo "ok   $(basename "$1"): $(ldd "$1" | wc -l) shared libraries, none of them MuJoCo or OSMesa"
