#include "harness/trajectory_file.h"

#include <cstdlib>
#include <cmath>
#include <fstream>
#include <optional>

#include "models/params.h"

namespace murk {

Trajectory ReadTrajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the trajectory file");
  Trajectory traj;
  std::string line;
  int line_no = 0;
  std::optional<bool> euroc;
  while (std::getline(in, line)) {
    ++line_no;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!euroc) euroc = line.find(',') != std::string::npos;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    double v[8];
    const char* c = line.c_str() + first;
    for (int k = 0; k < 8; ++k) {
      while (*c == ' ' || *c == '\t') ++c;
      if (*euroc && k > 0) {  // exactly one comma between fields
        if (*c != ',') throw ConfigError(where + "expected a comma after field " + std::to_string(k));
        ++c;
        while (*c == ' ' || *c == '\t') ++c;
      }
      char* end = nullptr;
      v[k] = std::strtod(c, &end);
      if (end == c)
        throw ConfigError(where + "expected 8 numbers (" +
                          (*euroc ? "EuRoC: t[ns],px,py,pz,qw,qx,qy,qz" : "TUM: t tx ty tz qx qy qz qw") + "), got " +
                          std::to_string(k));
      c = end;
      if (*euroc && k == 0 && (v[0] != std::floor(v[0]) || std::string(line.c_str() + first, c).find_first_of(".eE") != std::string::npos))
        throw ConfigError(where + "an EuRoC time stamp is whole nanoseconds (a TUM file has spaces, not commas)");
    }
    StampedPose s;
    if (*euroc) {
      s.t_s = v[0] * 1e-9;
      s.q = Eigen::Quaterniond(v[4], v[5], v[6], v[7]);
    } else {
      s.t_s = v[0];
      s.q = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    }
    s.p = Eigen::Vector3d(v[1], v[2], v[3]);
    if (!(s.q.norm() > 1e-6) || !s.p.allFinite() || !std::isfinite(s.t_s))
      throw ConfigError(where + "not a pose (a zero quaternion or a non-finite value)");
    s.q.normalize();
    if (!traj.empty() && s.t_s <= traj.back().t_s) throw ConfigError(where + "time stamps must increase");
    traj.push_back(s);
  }
  if (traj.empty()) throw ConfigError(path + ": no pose in the trajectory file");
  return traj;
}

}  // namespace murk
