#include "job.h"

#include <ctime>

namespace mds {

std::string iso8601(Clock::time_point t) {
  const std::time_t s = Clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* state_name(JobState s) {
  switch (s) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kSucceeded:
      return "succeeded";
    case JobState::kFailed:
      return "failed";
    default:
      return "cancelled";
  }
}

std::optional<JobState> state_from_name(const std::string& n) {
  for (JobState s :
       {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed, JobState::kCancelled})
    if (n == state_name(s)) return s;
  return std::nullopt;
}

JobParams::JobParams() : method{&md::default_method(), md::default_params(md::default_method())} {}

md::StatusOr<JobParams> parse_params(const std::multimap<std::string, std::string>& fields,
                                     md::MeshFormat input_format) {
  JobParams out;
  // The input's own format when it can carry the saliency, else glb.
  out.output = md::format_spec(input_format).keeps_saliency ? input_format : md::MeshFormat::kGlb;
  std::map<std::string, std::string, std::less<>> method_fields;
  const md::MethodSpec* method = &md::default_method();
  for (const auto& [key, value] : fields) {
    if (fields.count(key) > 1)  // which one was meant? Refused rather than guessed
      return md::InvalidInput("parameter " + key.substr(0, 40) + " is given more than once");
    if (key == "format" || key == "file") continue;  // the upload's own format; the multipart part
    if (key == "output") {
      const auto f = md::format_from_name(value);
      if (!f || !md::format_spec(*f).keeps_saliency)
        return md::Unprocessable("parameter output must be one of " + md::format_names(true) + ", got '" +
                                 value.substr(0, 40) + "'");
      out.output = *f;
    } else if (key == "draco") {
      if (value != "true" && value != "false" && value != "1" && value != "0")
        return md::Unprocessable("parameter draco must be true or false, got '" + value.substr(0, 40) + "'");
      out.draco = value == "true" || value == "1";
    } else if (key == "method") {
      method = md::find_method(value);
      if (!method)
        return md::Unprocessable("parameter method must be one of: " + md::method_names() + "; got '" +
                                 value.substr(0, 40) + "'");
    } else {
      method_fields[key] = value;  // checked against the method's own parameters below
    }
  }
  auto values = md::resolve_params(*method, method_fields);
  if (!values.ok())
    return md::Unprocessable(values.status().message() +
                             " (every method also takes output, draco and format)");
  out.method = {method, std::move(values).value()};
  if (out.draco && out.output == md::MeshFormat::kDrc)
    return md::Unprocessable("draco=true applies to glTF output; output=drc is always Draco");
  return out;
}

nlohmann::json JobParams::to_json() const {
  nlohmann::json j = {{"method", method.method->name}, {"output", md::format_name(output)}, {"draco", draco}};
  for (const md::ParamSpec& p : method.method->params) {
    const double v = method.values.at(p.name);
    if (p.type == md::ParamType::kInteger)
      j[p.name] = static_cast<int64_t>(v);
    else
      j[p.name] = v;
  }
  return j;
}

// Read back from a job record (or an older record: its parameters are re-checked, and those
// its method does not have are dropped).
std::optional<JobParams> JobParams::from_json(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  JobParams p;
  const md::MethodSpec* method = md::find_method(j.value("method", md::default_method().name));
  if (!method) return std::nullopt;
  md::ParamValues given;
  for (const md::ParamSpec& spec : method->params)
    if (auto it = j.find(spec.name); it != j.end() && it->is_number()) given[spec.name] = it->get<double>();
  auto values = md::resolve_params(*method, given);
  if (!values.ok()) return std::nullopt;
  p.method = {method, std::move(values).value()};
  const auto f = md::format_from_name(j.value("output", std::string("glb")));
  if (!f) return std::nullopt;
  p.output = *f;
  p.draco = j.value("draco", false);
  p.max_vertices = j.value("max_vertices", std::size_t{0});
  return p;
}

nlohmann::json statistics_to_json(const md::DocumentSummary& s, double queued_seconds, double run_seconds) {
  return {
      {"vertices", s.vertices},
      {"welded_vertices", s.welded_vertices},
      {"faces", s.faces},
      {"parts", s.parts},
      {"surface", s.surface},
      {"crease", s.crease},
      {"corner", s.corner},
      {"iterations", s.iterations},
      {"mean_displacement", s.mean_displacement},
      {"degenerate_faces", s.report.degenerate_faces},
      {"boundary_edges", s.report.boundary_edges},
      {"nonmanifold_edges", s.report.nonmanifold_edges},
      {"isolated_vertices", s.report.isolated_vertices},
      {"seconds", [&] {
         nlohmann::json seconds = {{"denoise", s.seconds}, {"queued", queued_seconds}, {"run", run_seconds}};
         for (const md::StageTime& stage : s.stages) seconds[stage.name] = stage.seconds;
         return seconds;
       }()}};
}

nlohmann::json job_to_json(const Job& job, int queue_position) {
  std::lock_guard<std::mutex> lock(job.mutex);
  const std::string self = "/v1/jobs/" + job.id;
  nlohmann::json j = {
      {"id", job.id},
      {"state", state_name(job.state)},
      {"progress", job.progress},
      {"stage", job.stage},
      {"iteration", job.iteration},
      {"iterations_total", job.total_iterations},
      {"queue_position", queue_position},
      {"created_at", iso8601(job.created)},
      {"parameters", job.params.to_json()},
      {"input", {{"format", md::format_name(job.input_format)}, {"bytes", job.input_bytes}}},
      {"links", {{"self", self}, {"events", self + "/events"}}},
  };
  if (job.started) j["started_at"] = iso8601(*job.started);
  if (job.finished) j["finished_at"] = iso8601(*job.finished);
  if (job.state == JobState::kSucceeded) {
    j["links"]["result"] = self + "/result";
    j["result"] = {{"format", md::format_name(job.params.output)}, {"bytes", job.result_bytes}};
  }
  if (!job.statistics.is_null()) j["statistics"] = job.statistics;
  if (job.error) j["error"] = job.error->to_json(self);
  return j;
}

}  // namespace mds
