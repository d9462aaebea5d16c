#include "job.h"

#include <charconv>
#include <cmath>
#include <ctime>

namespace mds {

namespace {

// One numeric parameter: name, range, default (for /v1/info and the checks below).
struct NumericParam {
  const char* name;
  double min, max;
  bool integer;
  const char* description;
};
constexpr NumericParam kNumeric[] = {
    {"crease_angle", 0.0, 180.0, false, "crease angle phi in degrees (Eq. 11), exclusive range"},
    {"iterations", 0, 1000, true, "vertex iterations N"},
    {"tensor_iterations", 0, 100, true, "tensor smoothing passes T per iteration"},
};

}  // namespace

std::string iso8601(Clock::time_point t) {
  const std::time_t s = Clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

namespace {

std::optional<Problem> parse_number(const std::string& key, const std::string& value, double& out) {
  const NumericParam* spec = nullptr;
  for (const NumericParam& p : kNumeric)
    if (key == p.name) spec = &p;
  const char* end = value.data() + value.size();
  const auto r = std::from_chars(value.data(), end, out);
  const bool exclusive = key == "crease_angle";
  if (r.ec != std::errc() || r.ptr != end || !std::isfinite(out))
    return make_problem(422, "parameter " + key + " must be a number, got '" + value.substr(0, 40) + "'");
  const bool below = exclusive ? out <= spec->min : out < spec->min;
  const bool above = exclusive ? out >= spec->max : out > spec->max;
  if (below || above || (spec->integer && out != std::floor(out)))
    return make_problem(422, "parameter " + key + " must be " + (spec->integer ? "an integer " : "") + "in " +
                                 (exclusive ? "(" : "[") + std::to_string(static_cast<int>(spec->min)) + ", " +
                                 std::to_string(static_cast<int>(spec->max)) + (exclusive ? ")" : "]") + ", got " + value);
  return std::nullopt;
}

}  // namespace

const char* state_name(JobState s) {
  switch (s) {
    case JobState::kQueued: return "queued";
    case JobState::kRunning: return "running";
    case JobState::kSucceeded: return "succeeded";
    case JobState::kFailed: return "failed";
    default: return "cancelled";
  }
}

std::optional<JobState> state_from_name(const std::string& n) {
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed, JobState::kCancelled})
    if (n == state_name(s)) return s;
  return std::nullopt;
}

std::optional<Problem> parse_params(const std::multimap<std::string, std::string>& fields, md::MeshFormat input_format,
                                    JobParams& out) {
  out = JobParams{};
  const bool gltf_family = input_format == md::MeshFormat::kGlb || input_format == md::MeshFormat::kGltf ||
                           input_format == md::MeshFormat::kDrc;
  out.output = gltf_family ? input_format : md::MeshFormat::kGlb;
  for (const auto& [key, value] : fields) {
    if (fields.count(key) > 1)  // which one was meant? Refused rather than guessed
      return make_problem(400, "parameter " + key.substr(0, 40) + " is given more than once");
    if (key == "format" || key == "file") continue;  // the upload's own format; the multipart part
    if (key == "crease_angle" || key == "iterations" || key == "tensor_iterations") {
      double v = 0;
      if (auto p = parse_number(key, value, v)) return p;
      if (key == "crease_angle") out.ntf.crease_angle_deg = v;
      if (key == "iterations") {
        out.ntf.iterations = static_cast<int>(v);
        out.iterations_given = true;
      }
      if (key == "tensor_iterations") out.ntf.tensor_iterations = static_cast<int>(v);
    } else if (key == "output") {
      const auto f = md::format_from_name(value);
      if (!f || (*f != md::MeshFormat::kGlb && *f != md::MeshFormat::kGltf && *f != md::MeshFormat::kDrc))
        return make_problem(422, "parameter output must be glb, gltf or drc, got '" + value.substr(0, 40) + "'");
      out.output = *f;
    } else if (key == "draco") {
      if (value != "true" && value != "false" && value != "1" && value != "0")
        return make_problem(422, "parameter draco must be true or false, got '" + value.substr(0, 40) + "'");
      out.draco = value == "true" || value == "1";
    } else if (key == "method") {
      if (!md::method_from_name(value)) {
        std::string names;
        for (md::Method m : md::all_methods()) names += std::string(names.empty() ? "" : ", ") + md::method_name(m);
        return make_problem(422, "parameter method must be one of: " + names + "; got '" + value.substr(0, 40) + "'");
      }
      out.method = value;
    } else {
      return make_problem(422, "unknown parameter '" + key.substr(0, 40) +
                                   "'; known: crease_angle, iterations, tensor_iterations, output, draco, method, format");
    }
  }
  if (out.draco && out.output == md::MeshFormat::kDrc)
    return make_problem(422, "draco=true applies to glTF output; output=drc is always Draco");
  return std::nullopt;
}

md::MethodOptions JobParams::method_options() const {
  md::MethodOptions o;
  o.method = md::method_from_name(method).value_or(md::Method::kNtf);
  o.ntf = ntf;
  md::set_crease_angle(o, ntf.crease_angle_deg);
  if (iterations_given) md::set_main_iterations(o, ntf.iterations);
  return o;
}

nlohmann::json JobParams::to_json() const {
  return {{"method", method},
          {"crease_angle", ntf.crease_angle_deg},
          {"iterations", md::main_iterations(method_options())},
          {"tensor_iterations", ntf.tensor_iterations},
          {"output", md::format_name(output)},
          {"draco", draco}};
}

nlohmann::json params_schema_json() {
  const md::NtfOptions defaults;
  nlohmann::json params = nlohmann::json::object();
  const double default_values[] = {defaults.crease_angle_deg, double(defaults.iterations), double(defaults.tensor_iterations)};
  for (std::size_t i = 0; i < std::size(kNumeric); ++i) {
    const NumericParam& p = kNumeric[i];
    params[p.name] = {{"type", p.integer ? "integer" : "number"}, {"minimum", p.min}, {"maximum", p.max},
                      {"default", default_values[i]}, {"description", p.description}};
  }
  params["crease_angle"]["exclusiveMinimum"] = true;
  params["crease_angle"]["exclusiveMaximum"] = true;
  params["output"] = {{"type", "string"}, {"enum", {"glb", "gltf", "drc"}}, {"default", "the input's format"}};
  params["draco"] = {{"type", "boolean"}, {"default", false}, {"description", "compress glTF output with KHR_draco_mesh_compression"}};
  std::vector<std::string> names;
  for (md::Method m : md::all_methods()) names.push_back(md::method_name(m));
  params["method"] = {{"type", "string"}, {"enum", names}, {"default", "ntf"}};
  return params;
}

std::optional<JobParams> JobParams::from_json(const nlohmann::json& j) {
  if (!j.is_object()) return std::nullopt;
  JobParams p;
  p.method = j.value("method", p.method);
  p.ntf.crease_angle_deg = j.value("crease_angle", p.ntf.crease_angle_deg);
  p.ntf.iterations = j.value("iterations", p.ntf.iterations);
  p.iterations_given = j.value("iterations_given", true);
  p.ntf.tensor_iterations = j.value("tensor_iterations", p.ntf.tensor_iterations);
  const auto f = md::format_from_name(j.value("output", std::string("glb")));
  if (!f) return std::nullopt;
  p.output = *f;
  p.draco = j.value("draco", false);
  return p;
}

nlohmann::json statistics_to_json(const md::DocumentSummary& s, double queued_seconds, double run_seconds) {
  return {{"vertices", s.vertices}, {"welded_vertices", s.welded_vertices}, {"faces", s.faces}, {"parts", s.parts},
          {"surface", s.surface}, {"crease", s.crease}, {"corner", s.corner}, {"iterations", s.iterations},
          {"mean_displacement", s.mean_displacement},
          {"degenerate_faces", s.report.degenerate_faces}, {"boundary_edges", s.report.boundary_edges},
          {"nonmanifold_edges", s.report.nonmanifold_edges}, {"isolated_vertices", s.report.isolated_vertices},
          {"seconds", {{"tensors", s.seconds.tensors}, {"edges", s.seconds.edges}, {"smoothing", s.seconds.smoothing},
                       {"update", s.seconds.update}, {"saliency", s.seconds.saliency}, {"denoise", s.seconds.total},
                       {"queued", queued_seconds}, {"run", run_seconds}}}};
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
