#include "g2n/pipeline/latency.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace g2n {

double percentile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  const auto rank =
      static_cast<std::size_t>(std::max(1.0, std::ceil(q * static_cast<double>(samples.size()))));
  auto nth = samples.begin() + static_cast<std::ptrdiff_t>(rank - 1);
  std::nth_element(samples.begin(), nth, samples.end());
  return *nth;
}

std::optional<LatencyGrowthWindows> latencyGrowthWindows(const std::vector<double>& samples) {
  if (samples.size() < 250) return std::nullopt;
  return LatencyGrowthWindows{percentile({samples.begin() + 50, samples.begin() + 150}, 0.5),
                              percentile({samples.end() - 100, samples.end()}, 0.5)};
}

std::optional<double> latencyGrowth(const std::vector<double>& samples) {
  const auto w = latencyGrowthWindows(samples);
  if (!w || !(w->early_ms > 0.0)) return std::nullopt;
  return w->late_ms / w->early_ms;
}

LatencySummary LatencyStats::summary(const std::string& stage) const {
  LatencySummary s;
  const auto it = samples_.find(stage);
  if (it == samples_.end() || it->second.empty()) return s;
  const auto& v = it->second;
  s.count = v.size();
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p50_ms = percentile(v, 0.5);
  s.p95_ms = percentile(v, 0.95);
  s.max_ms = *std::max_element(v.begin(), v.end());
  return s;
}

std::vector<std::string> LatencyStats::stages() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : samples_) out.push_back(k);
  return out;
}

const std::vector<double>& LatencyStats::samples(const std::string& stage) const {
  static const std::vector<double> kEmpty;
  const auto it = samples_.find(stage);
  return it == samples_.end() ? kEmpty : it->second;
}

}  // namespace g2n
