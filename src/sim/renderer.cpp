#include "g2n/sim/renderer.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "random.hpp"

namespace g2n::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kMaxCameraRange = 100.0f;

struct Mesh {
  std::vector<float> vertices;  // x y z, world frame
  std::vector<unsigned> indices;
  void vertex(const Vec3& p) {
    vertices.push_back(static_cast<float>(p.x()));
    vertices.push_back(static_cast<float>(p.y()));
    vertices.push_back(static_cast<float>(p.z()));
  }
  unsigned count() const { return static_cast<unsigned>(vertices.size() / 3); }
  void tri(unsigned a, unsigned b, unsigned c) {
    indices.push_back(a);
    indices.push_back(b);
    indices.push_back(c);
  }
};

void tessellate(const Primitive& p, Mesh& m) {
  const Isometry3& T = p.T_world_primitive;
  const Vec3& h = p.half_extents;
  const unsigned base = m.count();
  switch (p.kind) {
    case PrimitiveKind::kBox: {
      for (int i = 0; i < 8; ++i) {
        m.vertex(
            T * Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
      }
      static const unsigned faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        m.tri(base + f[0], base + f[1], base + f[2]);
        m.tri(base + f[0], base + f[2], base + f[3]);
      }
      break;
    }
    case PrimitiveKind::kCylinder: {
      const int n = 24;
      for (int i = 0; i < n; ++i) {
        const double a = 2.0 * kPi * i / n;
        m.vertex(T * Vec3(h.x() * std::cos(a), h.y() * std::sin(a), -h.z()));
        m.vertex(T * Vec3(h.x() * std::cos(a), h.y() * std::sin(a), h.z()));
      }
      m.vertex(T * Vec3(0, 0, -h.z()));
      m.vertex(T * Vec3(0, 0, h.z()));
      const unsigned cb = base + 2 * n, ct = cb + 1;
      for (int i = 0; i < n; ++i) {
        const unsigned j = static_cast<unsigned>((i + 1) % n);
        const unsigned b0 = base + 2 * static_cast<unsigned>(i), t0 = b0 + 1;
        const unsigned b1 = base + 2 * j, t1 = b1 + 1;
        m.tri(b0, b1, t1);
        m.tri(b0, t1, t0);
        m.tri(cb, b1, b0);
        m.tri(ct, t0, t1);
      }
      break;
    }
    case PrimitiveKind::kEllipsoid: {
      const int rings = 10, segs = 20;
      for (int r = 0; r <= rings; ++r) {
        const double phi = kPi * r / rings;
        for (int s = 0; s < segs; ++s) {
          const double th = 2.0 * kPi * s / segs;
          m.vertex(T * Vec3(h.x() * std::sin(phi) * std::cos(th),
                            h.y() * std::sin(phi) * std::sin(th), h.z() * std::cos(phi)));
        }
      }
      for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segs; ++s) {
          const unsigned a = base + static_cast<unsigned>(r * segs + s);
          const unsigned b = base + static_cast<unsigned>(r * segs + (s + 1) % segs);
          const unsigned c = a + segs, d = b + segs;
          if (r > 0) m.tri(a, b, d);
          if (r < rings - 1) m.tri(a, d, c);
        }
      }
      break;
    }
  }
}

Rgb8 classColor(ClassId c, std::uint64_t instance) {
  const std::uint64_t h = detail::splitmix64(static_cast<std::uint64_t>(c) * 7919ULL + 17ULL);
  const std::uint64_t hi = detail::splitmix64(instance * 104729ULL + 3ULL);
  const auto ch = [&](int shift) {
    const double base = 60.0 + static_cast<double>((h >> shift) & 0xFF) * (170.0 / 255.0);
    const double tint = (static_cast<double>((hi >> shift) & 0xFF) / 255.0 - 0.5) * 30.0;
    return std::clamp(base + tint, 0.0, 255.0);
  };
  return Rgb8{static_cast<std::uint8_t>(ch(0)), static_cast<std::uint8_t>(ch(8)),
              static_cast<std::uint8_t>(ch(16))};
}

// Lambert-like shade and distance fog of the 16 hits of a packet (garbage for lanes without a
// hit; they are not used). The arithmetic is exactly that of Eigen's n.normalize() and
// n.dot(light) on Vector3f (sums x + (y + z), n / |n| only when |n|^2 > 0), done four lanes at a
// time; the sign of n does not matter under the absolute value.
void shadePacket(const RTCRayHit16& rh, const Eigen::Vector3f& light, float* shade, float* fog) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), sign = _mm_set1_ps(-0.0f);
  const __m128 lx = _mm_set1_ps(light.x()), ly = _mm_set1_ps(light.y()),
               lz = _mm_set1_ps(light.z());
  for (int q = 0; q < 16; q += 4) {
    __m128 nx = _mm_loadu_ps(rh.hit.Ng_x + q), ny = _mm_loadu_ps(rh.hit.Ng_y + q),
           nz = _mm_loadu_ps(rh.hit.Ng_z + q);
    const __m128 sq =
        _mm_add_ps(_mm_mul_ps(nx, nx), _mm_add_ps(_mm_mul_ps(ny, ny), _mm_mul_ps(nz, nz)));
    const __m128 positive = _mm_cmpgt_ps(sq, zero);
    const __m128 len =
        _mm_or_ps(_mm_and_ps(positive, _mm_sqrt_ps(sq)), _mm_andnot_ps(positive, one));
    nx = _mm_div_ps(nx, len);
    ny = _mm_div_ps(ny, len);
    nz = _mm_div_ps(nz, len);
    const __m128 cosine =
        _mm_add_ps(_mm_mul_ps(nx, lx), _mm_add_ps(_mm_mul_ps(ny, ly), _mm_mul_ps(nz, lz)));
    _mm_store_ps(shade + q,
                 _mm_add_ps(_mm_set1_ps(0.45f),
                            _mm_mul_ps(_mm_set1_ps(0.55f), _mm_andnot_ps(sign, cosine))));
    const __m128 t = _mm_loadu_ps(rh.ray.tfar + q);
    _mm_store_ps(fog + q, _mm_div_ps(one, _mm_add_ps(one, _mm_mul_ps(_mm_set1_ps(0.01f), t))));
  }
#else
  for (int i = 0; i < 16; ++i) {
    float nx = rh.hit.Ng_x[i], ny = rh.hit.Ng_y[i], nz = rh.hit.Ng_z[i];
    const float sq = nx * nx + (ny * ny + nz * nz);
    if (sq > 0.0f) {
      const float len = std::sqrt(sq);
      nx /= len;
      ny /= len;
      nz /= len;
    }
    shade[i] = 0.45f + 0.55f * std::abs(nx * light.x() + (ny * light.y() + nz * light.z()));
    fog[i] = 1.0f / (1.0f + 0.01f * rh.ray.tfar[i]);
  }
#endif
}

void checkDevice(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) {
    throw std::runtime_error(std::string("Renderer: Embree error ") + std::to_string(e) + " in " +
                             what);
  }
}

}  // namespace

void RgbdSensorSpec::validate() const {
  intrinsics.validate();
  if (!(noise_sigma_base_m >= 0.0) || !(noise_sigma_quadratic >= 0.0)) {
    throw std::invalid_argument("RgbdSensorSpec: noise sigmas must not be negative");
  }
  if (!(edge_jump_m > 0.0)) throw std::invalid_argument("RgbdSensorSpec.edge_jump_m: must be > 0");
  if (!(edge_hole_probability >= 0.0 && edge_hole_probability <= 1.0)) {
    throw std::invalid_argument("RgbdSensorSpec.edge_hole_probability: must be within [0, 1]");
  }
  if (!(random_hole_probability >= 0.0 && random_hole_probability <= 1.0)) {
    throw std::invalid_argument("RgbdSensorSpec.random_hole_probability: must be within [0, 1]");
  }
}

void LidarSpec::validate() const {
  if (points_per_sweep <= 0 || points_per_sweep > 10'000'000) {
    throw std::invalid_argument("LidarSpec.points_per_sweep: must be within [1, 1e7]");
  }
  if (!(min_elevation_deg >= -90.0 && max_elevation_deg <= 90.0 &&
        min_elevation_deg < max_elevation_deg)) {
    throw std::invalid_argument("LidarSpec: elevation range must satisfy -90 <= min < max <= 90");
  }
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) {
    throw std::invalid_argument("LidarSpec: ranges must satisfy 0 <= min_range_m < max_range_m");
  }
  if (!(range_noise_sigma_m >= 0.0)) {
    throw std::invalid_argument("LidarSpec.range_noise_sigma_m: must not be negative");
  }
}

struct Renderer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<std::uint64_t> instance_of_geom;
  std::vector<ClassId> class_of_geom;
  std::vector<Rgb8> color_of_geom;  // class colour with the instance tint
  std::size_t triangles = 0;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Renderer::Renderer(const World& world) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("Renderer: cannot create an Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (const auto& o : world.objects) {
    Mesh mesh;
    for (const auto& p : o.primitives) tessellate(p, mesh);
    if (mesh.indices.empty()) continue;
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.count()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.indices.size() / 3));
    checkDevice(impl_->device, "rtcSetNewGeometryBuffer");
    std::copy(mesh.vertices.begin(), mesh.vertices.end(), v);
    std::copy(mesh.indices.begin(), mesh.indices.end(), idx);
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    if (impl_->instance_of_geom.size() <= id) {
      impl_->instance_of_geom.resize(id + 1, 0);
      impl_->class_of_geom.resize(id + 1, kNoClass);
      impl_->color_of_geom.resize(id + 1);
    }
    impl_->instance_of_geom[id] = o.gt.instance;
    impl_->class_of_geom[id] = o.gt.class_id;
    impl_->color_of_geom[id] = classColor(o.gt.class_id, o.gt.instance);
    impl_->triangles += mesh.indices.size() / 3;
  }
  rtcCommitScene(impl_->scene);
  checkDevice(impl_->device, "rtcCommitScene");
}

Renderer::~Renderer() = default;

std::size_t Renderer::triangleCount() const { return impl_->triangles; }

std::optional<RayHit> Renderer::castRay(const Vec3& origin_W, const Vec3& dir_W,
                                        double max_distance) const {
  const double len = dir_W.norm();
  if (!(len > 0.0) || !(max_distance > 0.0)) return std::nullopt;
  const Vec3 d = dir_W / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin_W.x());
  rh.ray.org_y = static_cast<float>(origin_W.y());
  rh.ray.org_z = static_cast<float>(origin_W.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_distance);
  rh.ray.mask = 0xFFFFFFFF;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit hit;
  hit.distance = rh.ray.tfar;
  hit.instance = impl_->instance_of_geom[rh.hit.geomID];
  Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  n.normalize();
  if (n.dot(d) > 0) n = -n;
  hit.normal_W = n;
  return hit;
}

RgbdFrame Renderer::renderRgbd(const RgbdSensorSpec& spec, const Isometry3& T_world_camera,
                               KeyframeId frame, std::uint64_t seed) const {
  RgbdFrame out;
  renderRgbd(spec, T_world_camera, frame, seed, out);
  return out;
}

void Renderer::renderRgbd(const RgbdSensorSpec& spec, const Isometry3& T_world_camera,
                          KeyframeId frame, std::uint64_t seed, RgbdFrame& out) const {
  const auto& K = spec.intrinsics;
  const int W = K.width, H = K.height;
  // Every pixel of every image is written below, so buffers of the right size are reused as they
  // are. Fresh ones are first touched on all cores: page faults dominate a fresh 640x480 frame.
  tbb::parallel_invoke(
      [&] {
        if (!out.rgb.sameSize(W, H)) out.rgb = RgbImage(W, H);
      },
      [&] {
        if (!out.depth_true_m.sameSize(W, H)) out.depth_true_m = DepthImage(W, H);
      },
      [&] {
        if (!out.depth_m.sameSize(W, H)) out.depth_m = DepthImage(W, H);
      },
      [&] {
        if (!out.instance_ids.sameSize(W, H)) out.instance_ids = SegmentIdImage(W, H);
      });
  Rgb8* const rgb = out.rgb.data();
  float* const depth_true = out.depth_true_m.data();
  float* const depth = out.depth_m.data();
  std::uint32_t* const ids = out.instance_ids.data();

  const Eigen::Matrix3f R = T_world_camera.linear().cast<float>();
  const Eigen::Vector3f o = T_world_camera.translation().cast<float>();
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy);
  const float cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
  const Eigen::Vector3f light = Eigen::Vector3f(0.3f, 0.5f, 1.0f).normalized();
  const int tiles_x = (W + 3) / 4;
  const int tiles_y = (H + 3) / 4;
  const Impl& impl = *impl_;
  // Normalised image coordinates of every column and row (padded to whole tiles).
  std::vector<float> x_n(static_cast<std::size_t>(tiles_x) * 4),
      y_n(static_cast<std::size_t>(tiles_y) * 4);
  for (std::size_t u = 0; u < x_n.size(); ++u) x_n[u] = (static_cast<float>(u) - cx) / fx;
  for (std::size_t v = 0; v < y_n.size(); ++v) y_n[v] = (static_cast<float>(v) - cy) / fy;

  // 4x4 pixel tiles as coherent 16-ray packets.
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_y), [&](const tbb::blocked_range<int>& rows) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    alignas(16) float shade[16], fog[16];
    for (int ty = rows.begin(); ty < rows.end(); ++ty) {
      for (int tx = 0; tx < tiles_x; ++tx) {
        for (int i = 0; i < 16; ++i) {
          const int u = tx * 4 + (i & 3), v = ty * 4 + (i >> 2);
          valid[i] = (u < W && v < H) ? -1 : 0;
          // Ray direction with unit optical-axis component, so t is the depth along z.
          const Eigen::Vector3f d_C(x_n[static_cast<std::size_t>(u)],
                                    y_n[static_cast<std::size_t>(v)], 1.0f);
          const Eigen::Vector3f d = R * d_C;
          rh.ray.org_x[i] = o.x();
          rh.ray.org_y[i] = o.y();
          rh.ray.org_z[i] = o.z();
          rh.ray.dir_x[i] = d.x();
          rh.ray.dir_y[i] = d.y();
          rh.ray.dir_z[i] = d.z();
          rh.ray.tnear[i] = 0.01f;
          rh.ray.tfar[i] = kMaxCameraRange;
          rh.ray.mask[i] = 0xFFFFFFFF;
          rh.ray.flags[i] = 0;
          rh.ray.time[i] = 0.0f;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, impl.scene, &ctx, &rh);
        shadePacket(rh, light, shade, fog);
        for (int i = 0; i < 16; ++i) {
          if (!valid[i]) continue;
          const int u = tx * 4 + (i & 3), v = ty * 4 + (i >> 2);
          const std::size_t px = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) +
                                 static_cast<std::size_t>(u);
          const unsigned g = rh.hit.geomID[i];
          if (g == RTC_INVALID_GEOMETRY_ID) {
            depth_true[px] = 0.0f;
            ids[px] = 0;
            rgb[px] = Rgb8{0, 0, 0};
            continue;
          }
          depth_true[px] = rh.ray.tfar[i];
          ids[px] = static_cast<std::uint32_t>(impl.instance_of_geom[g]);
          const Rgb8 base = impl.color_of_geom[g];
          const float shade_i = shade[i], fog_i = fog[i];
          const auto mix = [&](std::uint8_t c) {
            // min/max instead of std::clamp: branch-free, same value for every finite input.
            return static_cast<std::uint8_t>(std::min(
                std::max(static_cast<float>(c) * shade_i * fog_i + 200.0f * (1.0f - fog_i), 0.0f),
                255.0f));
          };
          rgb[px] = Rgb8{mix(base.r), mix(base.g), mix(base.b)};
        }
      }
    }
  });

  // Sensor model: range limits, range-growing noise, holes at depth edges, random holes.
  const std::uint64_t frame_seed = detail::mixSeed(seed, frame, 0x52474244ULL);
  const float min_d = static_cast<float>(K.min_depth_m), max_d = static_cast<float>(K.max_depth_m);
  const float edge_jump = static_cast<float>(spec.edge_jump_m);
  const std::size_t row_len = static_cast<std::size_t>(W);
  tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
    // Inverse true depth of the rows above, at and below v, each computed once per pixel.
    std::vector<float> inverse(3 * row_len);
    float* inv_up = inverse.data();
    float* inv_at = inv_up + row_len;
    float* inv_down = inv_at + row_len;
    const auto invertRow = [&](int v, float* dst) {
      if (v < 0 || v >= H) return;
      const float* z = depth_true + static_cast<std::size_t>(v) * row_len;
      for (std::size_t u = 0; u < row_len; ++u) dst[u] = 1.0f / z[u];
    };
    if (spec.noise) {
      invertRow(rows.begin() - 1, inv_up);
      invertRow(rows.begin(), inv_at);
    }
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * row_len;
      const float* z_at = depth_true + row;
      float* depth_row = depth + row;
      if (!spec.noise) {
        for (std::size_t u = 0; u < row_len; ++u) {
          const float z = z_at[u];
          depth_row[u] = (z < min_d || z > max_d) ? 0.0f : z;
        }
        continue;
      }
      invertRow(v + 1, inv_down);
      const bool has_up = v > 0, has_down = v + 1 < H;
      const float* z_up = has_up ? z_at - row_len : z_at;
      const float* z_down = has_down ? z_at + row_len : z_at;
      for (int u = 0; u < W; ++u) {
        const auto uu = static_cast<std::size_t>(u);
        const float z = z_at[uu];
        depth_row[uu] = 0.0f;
        if (z < min_d || z > max_d) continue;
        const std::uint64_t h = detail::mixSeed(frame_seed, row + uu);
        // Depth edges: inverse depth is affine in (u, v) on a plane, so its second difference
        // flags discontinuities but not slanted floors; a missing neighbour is an edge too.
        const float iz = inv_at[uu];
        const auto jumps = [&](bool has0, bool has1, float z0, float z1, float iz0, float iz1) {
          if (z0 <= 0.0f || z1 <= 0.0f) return true;
          float second = 0.0f;
          if (has0 && has1) {
            second = iz0 + iz1 - 2.0f * iz;
          } else if (has0 || has1) {
            second = (has0 ? iz0 : iz1) - iz;
          }
          return std::abs(second) * z * z > edge_jump;
        };
        const bool has_left = u > 0, has_right = u + 1 < W;
        const bool edge =
            jumps(has_left, has_right, has_left ? z_at[uu - 1] : z, has_right ? z_at[uu + 1] : z,
                  has_left ? inv_at[uu - 1] : iz, has_right ? inv_at[uu + 1] : iz) ||
            jumps(has_up, has_down, z_up[uu], z_down[uu], has_up ? inv_up[uu] : iz,
                  has_down ? inv_down[uu] : iz);
        const double r = detail::toUnit(detail::splitmix64(h ^ 0x484F4C45ULL));
        if ((edge && r < spec.edge_hole_probability) || r > 1.0 - spec.random_hole_probability) {
          continue;
        }
        const double sigma = spec.noise_sigma_base_m + spec.noise_sigma_quadratic * z * z;
        const double noisy = z + sigma * detail::hashNormal(h);
        if (noisy >= min_d && noisy <= max_d) depth_row[uu] = static_cast<float>(noisy);
      }
      std::swap(inv_up, inv_at);
      std::swap(inv_at, inv_down);
    }
  });
}

LidarSweep Renderer::renderLidar(const LidarSpec& spec, const Isometry3& T_world_lidar,
                                 KeyframeId frame, std::uint64_t seed) const {
  const int n = spec.points_per_sweep;
  const std::uint64_t frame_seed = detail::mixSeed(seed, frame, 0x4C494441ULL);
  // Non-repetitive pattern (Livox-like): low-discrepancy azimuth/elevation with a per-sweep phase.
  const double phase_az = detail::toUnit(frame_seed);
  const double phase_el = detail::toUnit(detail::splitmix64(frame_seed));
  const double el0 = spec.min_elevation_deg * kPi / 180.0,
               el1 = spec.max_elevation_deg * kPi / 180.0;
  const double s0 = std::sin(el0), s1 = std::sin(el1);
  const Eigen::Matrix3f R = T_world_lidar.linear().cast<float>();
  const Eigen::Vector3f o = T_world_lidar.translation().cast<float>();
  const int packets = (n + 15) / 16;
  std::vector<Vec3f> pts(static_cast<std::size_t>(n));
  std::vector<std::uint64_t> inst(static_cast<std::size_t>(n), 0);
  std::vector<std::uint8_t> ok(static_cast<std::size_t>(n), 0);
  const Impl& impl = *impl_;
  tbb::parallel_for(tbb::blocked_range<int>(0, packets), [&](const tbb::blocked_range<int>& range) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    Eigen::Vector3f dirs_L[16];
    for (int p = range.begin(); p < range.end(); ++p) {
      for (int i = 0; i < 16; ++i) {
        const int k = p * 16 + i;
        valid[i] = k < n ? -1 : 0;
        const double fa = std::fmod(phase_az + k * 0.6180339887498949, 1.0);
        const double fe = std::fmod(phase_el + k * 0.7548776662466927, 1.0);
        const double az = 2.0 * kPi * fa;
        // Uniform over the sphere band between the elevation limits.
        const double el = std::asin(s0 + (s1 - s0) * fe);
        dirs_L[i] = Eigen::Vector3f(static_cast<float>(std::cos(el) * std::cos(az)),
                                    static_cast<float>(std::cos(el) * std::sin(az)),
                                    static_cast<float>(std::sin(el)));
        const Eigen::Vector3f d = R * dirs_L[i];
        rh.ray.org_x[i] = o.x();
        rh.ray.org_y[i] = o.y();
        rh.ray.org_z[i] = o.z();
        rh.ray.dir_x[i] = d.x();
        rh.ray.dir_y[i] = d.y();
        rh.ray.dir_z[i] = d.z();
        rh.ray.tnear[i] = static_cast<float>(spec.min_range_m);
        rh.ray.tfar[i] = static_cast<float>(spec.max_range_m);
        rh.ray.mask[i] = 0xFFFFFFFF;
        rh.ray.flags[i] = 0;
        rh.ray.time[i] = 0.0f;
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, impl.scene, &ctx, &rh);
      for (int i = 0; i < 16; ++i) {
        const int k = p * 16 + i;
        if (!valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        double dist = rh.ray.tfar[i];
        if (spec.range_noise_sigma_m > 0.0) {
          dist += spec.range_noise_sigma_m *
                  detail::hashNormal(detail::mixSeed(frame_seed, static_cast<std::uint64_t>(k)));
        }
        if (dist < spec.min_range_m || dist > spec.max_range_m) continue;
        const auto ks = static_cast<std::size_t>(k);
        pts[ks] = dirs_L[i] * static_cast<float>(dist);
        inst[ks] = impl.instance_of_geom[rh.hit.geomID[i]];
        ok[ks] = 1;
      }
    }
  });
  LidarSweep sweep;
  sweep.points_L.reserve(static_cast<std::size_t>(n));
  sweep.instances.reserve(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (!ok[k]) continue;
    sweep.points_L.push_back(pts[k]);
    sweep.instances.push_back(inst[k]);
  }
  return sweep;
}

}  // namespace g2n::sim
