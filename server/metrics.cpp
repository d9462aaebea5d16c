#include "metrics.h"

#include <charconv>

namespace mds {

namespace {

std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  return std::string(buf, r.ptr);
}

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::observe(double value) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t i = 0;
  while (i < bounds_.size() && value > bounds_[i]) ++i;
  ++counts_[i];
  sum_ += value;
  ++count_;
}

void Histogram::render(std::string& out, const std::string& name, const std::string& help) const {
  std::lock_guard<std::mutex> lock(mutex_);
  out += "# HELP " + name + " " + help + "\n# TYPE " + name + " histogram\n";
  uint64_t cumulative = 0;
  for (std::size_t i = 0; i < bounds_.size(); ++i) {
    cumulative += counts_[i];
    out += name + "_bucket{le=\"" + number(bounds_[i]) + "\"} " + std::to_string(cumulative) + "\n";
  }
  cumulative += counts_.back();
  out += name + "_bucket{le=\"+Inf\"} " + std::to_string(cumulative) + "\n";
  out += name + "_sum " + number(sum_) + "\n" + name + "_count " + std::to_string(count_) + "\n";
}

void Metrics::count_request(const std::string& route, int status) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, status}];
}

std::string Metrics::render(const std::map<std::string, double>& gauges) const {
  std::string out;
  for (const auto& [name, value] : gauges) {
    const std::size_t brace = name.find('{');
    const std::string base = name.substr(0, brace);
    if (out.find("# TYPE " + base + " ") == std::string::npos) out += "# TYPE " + base + " gauge\n";
    out += name + " " + number(value) + "\n";
  }
  auto counter = [&](const char* name, const char* help, uint64_t v) {
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " counter\n" + name + " " +
           std::to_string(v) + "\n";
  };
  counter("meshdenoise_bytes_in_total", "Upload bytes received", bytes_in.load());
  counter("meshdenoise_bytes_out_total", "Result bytes sent", bytes_out.load());
  counter("meshdenoise_vertices_processed_total", "Vertices of finished jobs", vertices_processed.load());
  out +=
      "# HELP meshdenoise_jobs_finished_total Jobs that reached a terminal state\n# TYPE meshdenoise_jobs_finished_total counter\n";
  out += "meshdenoise_jobs_finished_total{state=\"succeeded\"} " +
         std::to_string(jobs_finished_succeeded.load()) + "\n";
  out += "meshdenoise_jobs_finished_total{state=\"failed\"} " + std::to_string(jobs_finished_failed.load()) +
         "\n";
  out += "meshdenoise_jobs_finished_total{state=\"cancelled\"} " +
         std::to_string(jobs_finished_cancelled.load()) + "\n";
  job_seconds.render(out, "meshdenoise_job_duration_seconds", "Time from start to result of finished jobs");
  upload_bytes.render(out, "meshdenoise_upload_size_bytes", "Size of accepted uploads");
  out +=
      "# HELP meshdenoise_http_requests_total HTTP requests by route and status\n# TYPE meshdenoise_http_requests_total counter\n";
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [key, n] : requests_)
    out += "meshdenoise_http_requests_total{route=\"" + key.first + "\",status=\"" +
           std::to_string(key.second) + "\"} " + std::to_string(n) + "\n";
  return out;
}

}  // namespace mds
