#include "sim/obscurants.h"

#include <algorithm>
#include <cmath>

namespace murk::sim {

double FogField::RelativeDensity(const Eigen::Vector3d& p_W, double t_s) const {
  const Eigen::Vector3d q = (p_W - params_.drift_m_s * t_s) / params_.density_scale_m;
  // The noise has a standard deviation of about 0.3: scale it to ±1.
  const double n = std::clamp(noise_(q) / 0.3, -1.0, 1.0);
  return std::max(0.0, 1.0 + params_.density_variation * n);
}

double FogField::OpticalLength(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W,
                               double range_m, double t_s) const {
  if (params_.density_variation <= 0.0) return range_m;
  // Three-point (midpoint rule) average of the density along the ray; ranges
  // past 30 m use the first 30 m's average (the texture averages out).
  const double span = std::min(range_m, 30.0);
  double sum = 0.0;
  for (double f : {1.0 / 6.0, 0.5, 5.0 / 6.0}) sum += RelativeDensity(origin_W + dir_W * (f * span), t_s);
  return range_m * sum / 3.0;
}

void DustCloud::StartPuff(const Eigen::Vector3d& p_vehicle, double ground_z) {
  const DustParams& p = params_;
  // Where the wall jet lifts it: uniform over the disc under the vehicle;
  // it leaves outward and up.
  const double angle = 2.0 * M_PI * uniform_(rng_);
  const double r = p.lift_radius_m * std::sqrt(uniform_(rng_));
  const Eigen::Vector3d out(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d centre(p_vehicle.x() + r * out.x(), p_vehicle.y() + r * out.y(),
                               ground_z + p.puff_radius_m);
  const Eigen::Vector3d v = p.lift_speed_m_s * (0.8 * out + Eigen::Vector3d(0, 0, 0.6 + 0.4 * uniform_(rng_)));
  const int index = static_cast<int>(puffs_.size());
  puffs_.push_back({v, next_id_++});
  const double u_rel = p.dispersion_speed_m_s;
  for (int i = 0; i < p.particles_per_puff; ++i) {
    Eigen::Vector3d pos = centre + p.puff_radius_m * Normal3();
    pos.z() = std::max(pos.z(), ground_z + 0.01);
    particles_.push_back({pos, u_rel * Normal3(), 0.0, index});
  }
}

void DustCloud::Step(double dt, const Eigen::Vector3d& p_vehicle, double thrust_ratio,
                     double ground_z) {
  const DustParams& p = params_;
  // Bursts: a Poisson process, its rate growing with thrust and with
  // proximity to the ground.
  const double height = p_vehicle.z() - ground_z;
  if (height < p.downwash_height_m && thrust_ratio > 0.05 && p.puff_rate_per_s > 0.0) {
    const double rate = p.puff_rate_per_s * thrust_ratio * (1.0 - height / p.downwash_height_m);
    const int n = std::poisson_distribution<int>(rate * dt)(rng_);
    for (int k = 0; k < n; ++k)
      if (static_cast<int>(particles_.size()) + p.particles_per_puff <= p.max_particles)
        StartPuff(p_vehicle, ground_z);
  }
  // Eddy velocities (of the puffs, and of each grain relative to its puff):
  // Ornstein–Uhlenbeck with time scale T and stationary rms u,
  //   v ← v·e^(−dt/T) + u·√(1 − e^(−2dt/T))·n.
  // A puff's launch velocity decays with the same T (drag of the still air).
  const double relax = std::exp(-dt / p.eddy_time_s);
  const double kick = std::sqrt(1.0 - relax * relax);
  for (auto& puff : puffs_) puff.v_W = puff.v_W * relax + p.eddy_speed_m_s * kick * Normal3();
  const Eigen::Vector3d settle(0.0, 0.0, p.settling_speed_m_s);
  for (auto& d : particles_) {
    d.v_W = d.v_W * relax + p.dispersion_speed_m_s * kick * Normal3();
    d.p_W += (puffs_[d.puff].v_W + d.v_W - settle) * dt;
    d.age_s += dt;
  }
  // Grains on the ground or too old leave; then puffs without grains.
  particles_.erase(std::remove_if(particles_.begin(), particles_.end(),
                                  [&](const DustParticle& d) {
                                    return d.age_s > p.lifetime_s || d.p_W.z() < ground_z;
                                  }),
                   particles_.end());
  std::vector<int> alive(puffs_.size(), 0);
  for (const auto& d : particles_) alive[d.puff] = 1;
  std::vector<int> new_index(puffs_.size(), -1);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < puffs_.size(); ++i)
    if (alive[i]) {
      new_index[i] = static_cast<int>(kept);
      puffs_[kept++] = puffs_[i];
    }
  puffs_.resize(kept);
  for (auto& d : particles_) d.puff = new_index[d.puff];
}

}  // namespace murk::sim
