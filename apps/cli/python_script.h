// The plotting and report scripts of tools/ run under Debian's interpreter
// (/usr/bin/python3, which sees python3-matplotlib and python3-numpy).
#pragma once

#include <string>
#include <vector>

namespace murk::cli {

/// Runs tools/<script> with `args`, its stdout discarded; true when it
/// exited 0.
bool RunPythonScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace murk::cli
