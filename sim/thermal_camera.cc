#include "sim/thermal_camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "models/messages.h"

namespace murk::sim {
namespace {

constexpr double kMinC = -60.0, kMaxC = 401.0, kStepC = 0.25;
constexpr int kDetailOctaves = 4;
constexpr int kTextureOctaves = 3;
// Row stripes for cv::parallel_for_: a few per thread, each long enough to
// reuse its tiles of surface detail.
constexpr double kParallelStripes = 8;

// The square of a surface's footprint at sample (v, u) of a grid of points
// (one per pixel, or per coarse-grid node): along each image axis the
// distance to the nearer neighbour on the same surface (so that a silhouette
// does not blur the surface beside it), the larger of the two axes; ∞ with
// no neighbour on the surface.
template <class Point>
typename Point::value_type SquaredSurfaceFootprint(const cv::Mat& ids, const cv::Mat& points, int v, int u) {
  using T = typename Point::value_type;
  const int id = ids.at<int>(v, u);
  auto along = [&](int dv, int du) {
    T best = std::numeric_limits<T>::infinity();
    for (int sgn : {-1, 1}) {
      const int vv = v + sgn * dv, uu = u + sgn * du;
      if (vv < 0 || vv >= ids.rows || uu < 0 || uu >= ids.cols || ids.at<int>(vv, uu) != id) continue;
      const Point d = points.at<Point>(vv, uu) - points.at<Point>(v, u);
      best = std::min(best, d.dot(d));
    }
    return best;
  };
  return std::max(along(0, 1), along(1, 0));
}

// The band limit of value noise of lattice `scale_m` sampled every
// s = √footprint_sq: an octave of lattice L is whole while L ≥ 4·s and gone
// at L = 2·s (ValueNoise3's fractional octave count), log2(scale / s) − 1.
template <class T>
T ResolvedOctaves(T scale_m, T footprint_sq) {
  return T(0.5) * std::log2(scale_m * scale_m / footprint_sq) - T(1);
}

// Per geom, the lattice of its material's detail (0: none).
std::vector<double> DetailScales(const std::vector<ThermalMaterial>& materials) {
  std::vector<double> scale;
  for (const ThermalMaterial& m : materials) scale.push_back(m.detail_amplitude_K > 0.0 ? m.detail_scale_m : 0.0);
  return scale;
}

double PlanckBand(double T_kelvin) {
  constexpr double h = 6.62607015e-34, c = 2.99792458e8, k = 1.380649e-23;
  constexpr double lo = 8e-6, hi = 14e-6;
  constexpr int n = 240;  // Simpson, even
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double lambda = lo + (hi - lo) * i / n;
    const double b = 2.0 * h * c * c / std::pow(lambda, 5) / std::expm1(h * c / (lambda * k * T_kelvin));
    sum += b * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
  }
  return sum * (hi - lo) / n / 3.0;
}

const std::vector<double>& RadianceTable() {
  static const std::vector<double> table = [] {
    std::vector<double> t;
    for (double c = kMinC; c <= kMaxC + 1e-9; c += kStepC) t.push_back(PlanckBand(c + 273.15));
    return t;
  }();
  return table;
}

// B(T) from the table `t` (RadianceTable()), linear between its entries.
inline double InterpolateRadiance(const std::vector<double>& t, double temperature_c) {
  const double x = (std::clamp(temperature_c, kMinC, kMaxC - kStepC) - kMinC) / kStepC;
  const auto i = static_cast<std::size_t>(x);
  return t[i] + (t[i + 1] - t[i]) * (x - static_cast<double>(i));
}

}  // namespace

double BandRadiance(double temperature_c) { return InterpolateRadiance(RadianceTable(), temperature_c); }

ThermalCamera::ThermalCamera(const ThermalCameraParams& params, double air_temperature_c,
                             std::vector<ThermalMaterial> geom_materials, std::vector<GeomSurface> geom_surfaces,
                             std::uint64_t seed)
    : params_(params),
      air_temperature_c_(air_temperature_c),
      geom_materials_(std::move(geom_materials)),
      geometry_(params.intrinsics),
      noise_(seed),
      bolometer_(params.time_constant_s),
      texture_(seed ^ 0x7E47E47EULL, kTextureOctaves),
      detail_(seed ^ 0xDE7A11EDULL, kDetailOctaves, std::move(geom_surfaces), DetailScales(geom_materials_)),
      rng_(seed ^ 0xF1F1F1ULL),
      next_ffc_ns_(params.ffc_period_s > 0 ? ToNanoseconds(params.ffc_period_s) : INT64_MAX) {
  const int W = params.intrinsics.width, H = params.intrinsics.height;
  std::normal_distribution<float> normal(0.0f, 1.0f);
  fpn_gain_.create(H, W, CV_32F);
  fpn_offset_.create(H, W, CV_32F);
  std::vector<float> column(W);
  for (auto& c : column) c = static_cast<float>(params.fpn_column_sigma_counts) * normal(rng_);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      fpn_gain_.at<float>(y, x) = static_cast<float>(params.fpn_gain_sigma) * normal(rng_);
      fpn_offset_.at<float>(y, x) =
          static_cast<float>(params.fpn_offset_sigma_counts) * normal(rng_) + column[x];
    }
}

double ThermalCamera::Counts(double radiance) const {
  const double T_ref = params_.reference_temperature_c;
  const double slope = (BandRadiance(T_ref + 0.5) - BandRadiance(T_ref - 0.5));  // per K
  return params_.reference_counts + (radiance - BandRadiance(T_ref)) / slope * params_.counts_per_K;
}

void ThermalCamera::ForceFfc(std::int64_t t_ns) {
  ffc_end_ns_ = t_ns + ToNanoseconds(params_.ffc_duration_s);
  drift_reset_pending_ = true;
}

cv::Mat ThermalCamera::Detail(const cv::Mat& ids, const cv::Mat& depth_m, const cv::Mat& normalized,
                              const Eigen::Isometry3d& T_W_C) {
  const int W = ids.cols, H = ids.rows, n_materials = static_cast<int>(geom_materials_.size());
  // Per geom: its detail's lattice (0: no detail; ids outside: background).
  auto scale = [&](int id) { return static_cast<float>(detail_.scale_m(id)); };
  auto has_detail = [&](int id) { return scale(id) > 0.0f; };
  bool some = false;
  for (int g = 0; g < n_materials; ++g) some = some || has_detail(g);
  if (!some) return cv::Mat();
  // The points in C of the pixels on detailed surfaces (only those are
  // read: the footprint reads neighbours on the same surface).
  cv::Mat p_C(H, W, CV_32FC3);
  bool any = false;
  for (int v = 0; v < H; ++v) {
    const int* id_row = ids.ptr<int>(v);
    const float* depth_row = depth_m.ptr<float>(v);
    const cv::Vec2f* ray_row = normalized.ptr<cv::Vec2f>(v);
    cv::Vec3f* p_row = p_C.ptr<cv::Vec3f>(v);
    for (int u = 0; u < W; ++u) {
      if (!has_detail(id_row[u])) continue;
      any = true;
      p_row[u] = depth_row[u] * cv::Vec3f(ray_row[u][0], ray_row[u][1], 1.0f);
    }
  }
  cv::Mat detail = cv::Mat::zeros(H, W, CV_32F);
  if (!any) return detail;
  detail_.BeginFrame(T_W_C);
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    SurfaceDetail::Sampler sample(detail_);
    for (int v = rows.start; v < rows.end; ++v) {
      const int* id_row = ids.ptr<int>(v);
      const cv::Vec3f* p_row = p_C.ptr<cv::Vec3f>(v);
      float* out = detail.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const int id = id_row[u];
        if (!has_detail(id)) continue;
        const float s_sq = SquaredSurfaceFootprint<cv::Vec3f>(ids, p_C, v, u);
        if (!std::isfinite(s_sq) || s_sq <= 0.0f) continue;
        const float octaves = ResolvedOctaves(scale(id), s_sq);
        if (octaves <= 0.0f) continue;
        out[u] = sample(id, Eigen::Vector3f(p_row[u][0], p_row[u][1], p_row[u][2]), octaves);
      }
    }
  }, kParallelStripes);
  return detail;
}

CameraFrame ThermalCamera::Form(const cv::Mat& render_ids, const cv::Mat& render_depth_m,
                                const ImagingConditions& c, std::int64_t t_ns) {
  if (t_ns >= next_ffc_ns_) {
    ForceFfc(t_ns);
    next_ffc_ns_ += ToNanoseconds(params_.ffc_period_s);
  }
  if (Frozen(t_ns)) return FrozenFrame(t_ns);
  StepDrift(t_ns);

  CameraFrame frame;
  frame.depth_m = geometry_.Nearest(render_depth_m);
  frame.dust_label = cv::Mat::zeros(frame.depth_m.rows, frame.depth_m.cols, CV_8U);
  // The emitted radiance on the render's pixel grid, resampled bilinearly
  // as the visible image is (a camera pixel integrates its footprint).
  const cv::Mat& rays = geometry_.render_normalized();
  const cv::Mat texture = SurfaceTexture(render_ids, render_depth_m, c.T_W_C);
  const cv::Mat detail = Detail(render_ids, render_depth_m, rays, c.T_W_C);
  cv::Mat L = geometry_.Linear(EmittedRadiance(render_ids, texture, detail));
  cv::Mat transmission = ThroughOpticsAndFog(frame.depth_m, c, L);
  // The dust label compares L with and without the grains where they fell
  // (dust_touches_); the whole dust-free L only for the twin.
  const bool dust_on = c.dust && c.dust->params().enabled;
  cv::Mat L_clean;
  if (dust_on) {
    if (c.dust_free) L_clean = L.clone();
    SplatThermalDust(frame.depth_m, c, transmission, L);
  }
  Output(L, L_clean, dust_on, t_ns, frame);
  last_ = frame;
  return frame;
}

CameraFrame ThermalCamera::FrozenFrame(std::int64_t t_ns) const {
  CameraFrame frozen = last_;
  frozen.image.t_ns = t_ns;
  frozen.image.frozen = true;
  if (!frozen.dust_free.data.empty()) {
    frozen.dust_free.t_ns = t_ns;
    frozen.dust_free.frozen = true;
  }
  return frozen;
}

void ThermalCamera::StepDrift(std::int64_t t_ns) {
  if (drift_reset_pending_) {
    drift_offset_ = 0.0;
    drift_gradient_.setZero();
    drift_reset_pending_ = false;
  }
  // Drift: a random walk of offset and shading since the last frame.
  const double step = last_t_ns_ >= 0 && t_ns > last_t_ns_
                          ? params_.drift_counts_per_rt_s * std::sqrt(ToSeconds(t_ns - last_t_ns_))
                          : 0.0;
  if (step > 0.0) {
    std::normal_distribution<double> normal(0.0, step);
    drift_offset_ += normal(rng_);
    drift_gradient_ += Eigen::Vector2d(normal(rng_), normal(rng_));
  }
  last_t_ns_ = t_ns;
}

cv::Mat ThermalCamera::SurfaceTexture(const cv::Mat& ids, const cv::Mat& depth, const Eigen::Isometry3d& T_W_C) {
  // Temperature texture on a coarse grid of world points, band-limited to
  // what the grid can carry: octaves whose lattice is finer than four grid
  // steps on the surface fade out (as Detail does per pixel), or bilinear
  // upsampling from the camera-fixed grid would alias them into a pattern
  // that moves with the camera.
  const cv::Mat& rays = geometry_.render_normalized();
  const int RW = ids.cols, RH = ids.rows;
  constexpr int kStep = 4;
  const int gw = RW / kStep + 2, gh = RH / kStep + 2;
  cv::Mat grid_ids(gh, gw, CV_32S), grid_W(gh, gw, CV_64FC3);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int u = std::min(gx * kStep, RW - 1), v = std::min(gy * kStep, RH - 1);
      grid_ids.at<int>(gy, gx) = ids.at<int>(v, u);
      const cv::Vec2f x_n = rays.at<cv::Vec2f>(v, u);
      const Eigen::Vector3d q = T_W_C * (depth.at<float>(v, u) * Eigen::Vector3d(x_n[0], x_n[1], 1.0));
      grid_W.at<cv::Vec3d>(gy, gx) = {q.x(), q.y(), q.z()};
    }
  cv::Mat coarse(gh, gw, CV_32F);
  ValueNoise3::Cache cache;  // neighbouring grid nodes share lattice cells
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int id = grid_ids.at<int>(gy, gx);
      const double scale = id >= 0 && id < static_cast<int>(geom_materials_.size())
                               ? geom_materials_[id].texture_scale_m : 1.0;
      const double footprint_sq = SquaredSurfaceFootprint<cv::Vec3d>(grid_ids, grid_W, gy, gx);
      const double octaves = std::isfinite(footprint_sq) ? ResolvedOctaves(scale, footprint_sq) : kTextureOctaves;
      const cv::Vec3d q = grid_W.at<cv::Vec3d>(gy, gx);
      coarse.at<float>(gy, gx) = static_cast<float>(
          texture_(Eigen::Vector3d(q[0], q[1], q[2]) / scale, std::clamp(octaves, 0.0, double(kTextureOctaves)), &cache) /
          0.3);
    }
  return UpsampleGrid(coarse, kStep, ids.size());
}

cv::Mat ThermalCamera::EmittedRadiance(const cv::Mat& ids, const cv::Mat& texture, const cv::Mat& detail) const {
  const double L_bg = BandRadiance(params_.background_temperature_c);
  const std::vector<double>& radiance_table = RadianceTable();
  const int n_materials = static_cast<int>(geom_materials_.size());
  cv::Mat L_render(ids.rows, ids.cols, CV_32F);
  for (int v = 0; v < ids.rows; ++v) {
    const int* id_row = ids.ptr<int>(v);
    const float* tex_row = texture.ptr<float>(v);
    const float* detail_row = detail.empty() ? nullptr : detail.ptr<float>(v);
    float* out = L_render.ptr<float>(v);
    for (int u = 0; u < ids.cols; ++u) {
      const int id = id_row[u];
      if (id < 0 || id >= n_materials) {
        out[u] = static_cast<float>(L_bg);
        continue;
      }
      const ThermalMaterial& m = geom_materials_[id];
      double T = m.temperature_c + m.texture_amplitude_K * tex_row[u];
      if (detail_row) T += m.detail_amplitude_K * detail_row[u];
      out[u] = static_cast<float>(m.emissivity * InterpolateRadiance(radiance_table, T) + (1.0 - m.emissivity) * L_bg);
    }
  }
  return L_render;
}

cv::Mat ThermalCamera::ThroughOpticsAndFog(const cv::Mat& depth_m, const ImagingConditions& c, cv::Mat& L) {
  const ThermalCameraParams& p = params_;
  if (p.optics_blur_sigma_px > 0.0)
    cv::GaussianBlur(L, L, cv::Size(0, 0), p.optics_blur_sigma_px, p.optics_blur_sigma_px, cv::BORDER_REPLICATE);
  if (p.time_constant_s > 0.0) L = bolometer_.Respond(L, OpticalFlow(depth_m, p.intrinsics, c.twist), c.t_s);
  cv::Mat transmission;
  if (c.fog && c.fog->params().enabled && c.fog->params().lwir_ratio > 0.0) {
    const double beta = c.fog->params().beta_visible_1_m() * c.fog->params().lwir_ratio;
    const cv::Mat length = FogOpticalLength(*c.fog, geometry_, c.T_W_C, depth_m, c.t_s);
    cv::exp(length * -beta, transmission);
    L = L.mul(transmission) + (1.0 - transmission) * BandRadiance(air_temperature_c_);
  }
  return transmission;
}

void ThermalCamera::SplatThermalDust(const cv::Mat& depth_m, const ImagingConditions& c, const cv::Mat& transmission,
                                     cv::Mat& L) {
  dust_touches_.Reset(static_cast<int>(L.total()));
  const double L_air = BandRadiance(air_temperature_c_);
  const float contrast = static_cast<float>(c.dust->params().thermal_contrast);
  SplatDust(c.dust->particles(), c.dust->params().particle_radius_m, geometry_, c.T_W_C, depth_m,
            transmission.empty() ? nullptr : &transmission,
            /*lens=*/nullptr,  // nearly transparent in the LWIR: its blur disc would not show
            [&](const Eigen::Vector3d&, int, int) {
              // At air temperature, and nearly transparent in the LWIR.
              return std::pair<double, double>(L_air, contrast);
            },
            &L, &dust_touches_);
}

void ThermalCamera::Output(const cv::Mat& L, const cv::Mat& L_clean, bool dust_on, std::int64_t t_ns,
                           CameraFrame& frame) {
  const int W = frame.depth_m.cols, H = frame.depth_m.rows;
  Image& img = frame.image;
  img.t_ns = t_ns;
  img.camera = CameraId::kThermal;
  img.format = Image::Format::kMono16;
  img.bit_depth = 14;
  img.width = W;
  img.height = H;
  img.data.resize(static_cast<std::size_t>(W) * H * 2);
  const NoiseTable::Stream noise = noise_.StartFrame();
  Expose(L, noise, reinterpret_cast<std::uint16_t*>(img.data.data()));
  if (!L_clean.empty()) {
    frame.dust_free = img;
    Expose(L_clean, noise, reinterpret_cast<std::uint16_t*>(frame.dust_free.data.data()));
  }
  if (!dust_on) return;
  // Dust pixels: where the dust moves the counts by more than 5 σ of the
  // temporal noise (Rose's criterion for seeing a spot).  Only pixels a
  // grain covered can qualify.
  const float a = CountsLine().first;
  const float threshold = 5.0f * static_cast<float>(params_.netd_K * params_.counts_per_K);
  const float* dusty = L.ptr<float>();
  unsigned char* label = frame.dust_label.ptr<unsigned char>();
  for (const DustTouches::Pixel& px : dust_touches_.pixels())
    if (std::abs(dusty[px.index] - px.clean) * a > threshold) label[px.index] = 255;
}

std::pair<float, float> ThermalCamera::CountsLine() const {
  const ThermalCameraParams& p = params_;
  const double T_ref = p.reference_temperature_c;
  const double slope = BandRadiance(T_ref + 0.5) - BandRadiance(T_ref - 0.5);
  return {static_cast<float>(p.counts_per_K / slope),
          static_cast<float>(p.reference_counts - BandRadiance(T_ref) * p.counts_per_K / slope)};
}

// Per row: the draws into a buffer, then a branch-free pass (vectorised by
// Eigen) up to the rounding to counts.
void ThermalCamera::Expose(const cv::Mat& L, NoiseTable::Stream noise, std::uint16_t* counts) const {
  const ThermalCameraParams& p = params_;
  const int W = L.cols, H = L.rows;
  const auto [a, b] = CountsLine();
  const float sigma = static_cast<float>(p.netd_K * p.counts_per_K);
  const float c_ref = static_cast<float>(p.reference_counts);
  // The shading's column term, once per frame.
  Eigen::ArrayXf column_drift(W);
  for (int u = 0; u < W; ++u) column_drift[u] = static_cast<float>(drift_gradient_.x() * (u / double(W) - 0.5));
  Eigen::ArrayXf n(W), value(W);
  for (int v = 0; v < H; ++v) {
    noise.Fill(n.data(), W);
    const Eigen::Map<const Eigen::ArrayXf> Lr(L.ptr<float>(v), W), g(fpn_gain_.ptr<float>(v), W),
        o(fpn_offset_.ptr<float>(v), W);
    const float row_drift = static_cast<float>(drift_offset_ + drift_gradient_.y() * (v / double(H) - 0.5));
    value = (c_ref + (1.0f + g) * (a * Lr + b - c_ref) + o + (row_drift + column_drift) + sigma * n)
                .max(0.0f).min(16383.0f) + 0.5f;
    std::uint16_t* out = counts + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u) out[u] = static_cast<std::uint16_t>(static_cast<int>(value[u]));
  }
}

}  // namespace murk::sim
