#pragma once
// Per-stage latency samples with percentile summaries (p50 / p95 / max), milliseconds.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace g2n {

struct LatencySummary {
  std::size_t count = 0;
  double mean_ms = 0.0;
  double p50_ms = 0.0;
  double p95_ms = 0.0;
  double max_ms = 0.0;
};

class LatencyStats {
 public:
  void add(const std::string& stage, double ms) { samples_[stage].push_back(ms); }
  // Nearest-rank percentiles of one stage; zeros when it has no samples.
  LatencySummary summary(const std::string& stage) const;
  std::vector<std::string> stages() const;
  const std::vector<double>& samples(const std::string& stage) const;
  void clear() { samples_.clear(); }

 private:
  std::map<std::string, std::vector<double>> samples_;
};

// Nearest-rank percentile (q in [0,1]) of unsorted samples; 0 for none.
double percentile(std::vector<double> samples, double q);

// Growth of per-keyframe latency over a run (issue 4: "flat as the map grows"): the median of the
// last 100 samples over the median of samples [50, 150), the 100th keyframe's neighbourhood past
// the start-up keyframes. nullopt for fewer than 250 samples (the windows would overlap) or a zero
// early median.
std::optional<double> latencyGrowth(const std::vector<double>& samples);
// The two medians latencyGrowth() divides (nullopt for fewer than 250 samples), for callers that
// set another run's figures against the same windows.
struct LatencyGrowthWindows {
  double early_ms = 0.0;  // median of samples [50, 150)
  double late_ms = 0.0;   // median of the last 100
};
std::optional<LatencyGrowthWindows> latencyGrowthWindows(const std::vector<double>& samples);

}  // namespace g2n
