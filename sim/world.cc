#include "sim/world.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "models/geometry.h"
#include "sim/mujoco_error.h"

namespace murk::sim {
namespace {

std::string XmlAttribute(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      default: out += c;
    }
  }
  return out;
}

// Loads <mujoco><option/><include env/><include vehicle/></mujoco> from an
// in-memory file, so that neither MJCF needs to know the other.
mjModel* LoadComposed(const WorldParams& params, const VehicleSpec& spec) {
  const std::string env_dir = std::filesystem::path(params.environment.path).parent_path().string() + "/";
  const std::string xml =
      "<mujoco model=\"murk\">\n"
      "  <option timestep=\"" + FormatDouble(1.0 / params.physics_rate_hz) +
      "\" gravity=\"0 0 " + FormatDouble(-kGravity_m_s2) + "\" integrator=\"Euler\"/>\n"
      // Asset files (textures, heightfields, meshes) are relative to the environment.
      "  <compiler meshdir=\"" + XmlAttribute(env_dir) + "\" texturedir=\"" + XmlAttribute(env_dir) + "\"/>\n"
      "  <include file=\"" + XmlAttribute(params.environment.path) + "\"/>\n"
      "  <include file=\"" + XmlAttribute(spec.mjcf.path) + "\"/>\n"
      "</mujoco>\n";
  // The VFS's files are freed also when MuJoCo's error handler throws.
  struct VfsDeleter {
    void operator()(mjVFS* v) const {
      mj_deleteVFS(v);
      delete v;
    }
  };
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* name = "murk_world.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw MujocoError("mujoco: cannot create the composed model in the VFS");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name)], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof error);
  if (!m)
    throw ConfigError(params.environment.path + " + " + spec.mjcf.path + ": MuJoCo cannot load: " +
                      error);
  return m;
}

int RequireId(const mjModel* m, int type, const char* name, const std::string& file) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw ConfigError(file + ": vehicle MJCF lacks '" + std::string(name) + "'");
  return id;
}

}  // namespace

World::World(const WorldParams& params, const VehicleSpec& spec) : params_(params), spec_(spec) {
  InstallMujocoErrorHandlers();
  m_ = LoadComposed(params, spec);
  const std::string& vfile = spec.mjcf.path;
  try {
    body_id_ = RequireId(m_, mjOBJ_BODY, "vehicle", vfile);
    const int jnt = m_->body_jntadr[body_id_];
    if (m_->body_jntnum[body_id_] != 1 || m_->jnt_type[jnt] != mjJNT_FREE)
      throw ConfigError(vfile + ": body 'vehicle' must have exactly one free joint");
    qpos_adr_ = m_->jnt_qposadr[jnt];
    qvel_adr_ = m_->jnt_dofadr[jnt];
    const int accel = RequireId(m_, mjOBJ_SENSOR, "imu_accel", vfile);
    accel_adr_ = m_->sensor_adr[accel];
    const int ground = RequireId(m_, mjOBJ_SITE, "ground_contact", vfile);

    // The vehicle body must be what the spec says, so that the controller and
    // the estimator (which know only the spec) see the simulated vehicle.
    const double mass = m_->body_mass[body_id_];
    Eigen::Vector3d inertia(m_->body_inertia + 3 * body_id_);
    const Eigen::Vector3d ipos(m_->body_ipos + 3 * body_id_);
    if (std::abs(mass - spec.mass_kg) > 1e-9 * spec.mass_kg ||
        (inertia - spec.inertia_kg_m2).norm() > 1e-9 * spec.inertia_kg_m2.norm())
      throw ConfigError(vfile + ": mass/inertia of body 'vehicle' differ from the vehicle spec");
    if (ipos.norm() > 1e-9 || std::abs(m_->body_iquat[4 * body_id_] - 1.0) > 1e-9)
      throw ConfigError(vfile + ": the inertial frame of 'vehicle' must be its body frame");

    timestep_ns_ = ToNanoseconds(m_->opt.timestep);
    d_ = mj_makeData(m_);
    // Rest the ground-contact site on the start point.
    const Eigen::Vector3d contact_B(m_->site_pos + 3 * ground);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(params.start_yaw_rad, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d p = params.start_position_m - q * contact_B + Eigen::Vector3d(0, 0, 1e-4);
    double* qpos = d_->qpos + qpos_adr_;
    qpos[0] = p.x(); qpos[1] = p.y(); qpos[2] = p.z();
    qpos[3] = q.w(); qpos[4] = q.x(); qpos[5] = q.y(); qpos[6] = q.z();
    Settle();
  } catch (...) {
    if (d_) mj_deleteData(d_);
    mj_deleteModel(m_);
    throw;
  }
}

void World::Settle() {
  // Dropped from 0.1 mm, the vehicle would fall freely for its first steps
  // (an IMU reading 0 g) and then bounce on its contacts (14.7 m/s²).  A
  // vehicle that stands on the ground reads 1 g from its first sample: let
  // it come to rest on its contacts, then start the clock there.
  // A start in the air (no contact within 50 ms of falling) stays where it is.
  const std::vector<double> start(d_->qpos, d_->qpos + m_->nq);
  const int touch_steps = static_cast<int>(0.05 / m_->opt.timestep);
  const int min_steps = static_cast<int>(0.2 / m_->opt.timestep);
  const int max_steps = static_cast<int>(5.0 / m_->opt.timestep);
  bool touched = false;
  for (int k = 0; k < max_steps; ++k) {
    mj_step(m_, d_);
    touched = touched || d_->ncon > 0;
    if (!touched && k >= touch_steps) break;
    const Eigen::Map<const Eigen::Matrix<double, 6, 1>> v(d_->qvel + qvel_adr_);
    if (k >= min_steps && v.norm() < 1e-6) break;
  }
  if (!touched) std::copy(start.begin(), start.end(), d_->qpos);
  for (int i = 0; i < m_->nv; ++i) d_->qvel[i] = 0.0;
  d_->time = 0.0;
  mj_forward(m_, d_);
}

World::~World() {
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

VehicleState World::State() const {
  VehicleState s;
  s.t_ns = time_ns_;
  const double* qpos = d_->qpos + qpos_adr_;
  const double* qvel = d_->qvel + qvel_adr_;
  s.p_W_B = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  s.q_W_B = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]).normalized();
  s.v_W = Eigen::Vector3d(qvel[0], qvel[1], qvel[2]);
  s.omega_B = Eigen::Vector3d(qvel[3], qvel[4], qvel[5]);  // free joint: local frame
  return s;
}

TruthSample World::Step(const RotorThrusts& command_N) {
  // Split step (Euler): kinematics at t, then the rotor wrench of the thrusts
  // at t, then accelerations, sensors at t and integration to t + dt.
  mj_step1(m_, d_);
  TruthSample truth;
  truth.state = State();
  const Eigen::Matrix3d R_W_B = truth.state.q_W_B.toRotationMatrix();
  const BodyWrench w = RotorWrench(spec_, thrust_N_, R_W_B.transpose() * truth.state.v_W);
  double* xfrc = d_->xfrc_applied + 6 * body_id_;
  Eigen::Map<Eigen::Vector3d> force_W(xfrc), torque_W(xfrc + 3);
  force_W = R_W_B * w.force_B;
  torque_W = R_W_B * w.torque_B;
  mj_step2(m_, d_);
  truth.f_B = Eigen::Vector3d(d_->sensordata + accel_adr_);
  thrust_N_ = StepMotorLag(spec_, m_->opt.timestep, thrust_N_, command_N);
  time_ns_ += timestep_ns_;
  return truth;
}

}  // namespace murk::sim

namespace murk::sim {

int World::SetLights(const std::string& prefix, bool on) {
  int count = 0;
  for (int i = 0; i < m_->nlight; ++i) {
    const char* name = mj_id2name(m_, mjOBJ_LIGHT, i);
    if (name && std::string(name).rfind(prefix, 0) == 0) {
      m_->light_active[i] = on ? 1 : 0;
      ++count;
    }
  }
  return count;
}

SpotLight World::Light(const std::string& name) const {
  SpotLight l;
  const int i = mj_name2id(m_, mjOBJ_LIGHT, name.c_str());
  if (i < 0) return l;
  l.on = m_->light_active[i] != 0;
  l.p_W = Eigen::Vector3d(d_->light_xpos + 3 * i);
  l.dir_W = Eigen::Vector3d(d_->light_xdir + 3 * i).normalized();
  l.cutoff_rad = Radians(m_->light_cutoff[i]);
  l.exponent = m_->light_exponent[i];
  l.attenuation = Eigen::Vector3d(m_->light_attenuation[3 * i], m_->light_attenuation[3 * i + 1],
                                  m_->light_attenuation[3 * i + 2]);
  l.intensity = (m_->light_diffuse[3 * i] + m_->light_diffuse[3 * i + 1] + m_->light_diffuse[3 * i + 2]) / 3.0;
  return l;
}

std::string World::GeomMaterial(int geom) const {
  const int mat = m_->geom_matid[geom];
  if (mat < 0) return "";
  const char* name = mj_id2name(m_, mjOBJ_MATERIAL, mat);
  return name ? name : "";
}

int World::geom_count() const { return m_->ngeom; }

double World::ThrustRatio() const {
  double sum = 0.0;
  for (double t : thrust_N_) sum += t;
  return sum / (spec_.mass_kg * kGravity_m_s2);
}

}  // namespace murk::sim
