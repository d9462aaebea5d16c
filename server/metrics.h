// Counters and histograms for GET /metrics (Prometheus text format 0.0.4).
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace mds {

class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void observe(double value);
  void render(std::string& out, const std::string& name, const std::string& help) const;

 private:
  std::vector<double> bounds_;
  mutable std::mutex mutex_;
  std::vector<uint64_t> counts_;  // one per bound, plus +Inf
  double sum_ = 0;
  uint64_t count_ = 0;
};

struct Metrics {
  Histogram job_seconds{{0.1, 0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600}};
  Histogram upload_bytes{{1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9}};
  std::atomic<uint64_t> bytes_in{0}, bytes_out{0}, vertices_processed{0};
  std::atomic<uint64_t> jobs_finished_succeeded{0}, jobs_finished_failed{0}, jobs_finished_cancelled{0};

  void count_request(const std::string& route, int status);
  // Everything above plus the gauges the caller passes (jobs by state, queue depth, ...).
  std::string render(const std::map<std::string, double>& gauges) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
};

}  // namespace mds
