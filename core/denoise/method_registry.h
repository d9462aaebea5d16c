// The table of denoising methods. Each method is one file in core/denoise/methods/ that defines
// a `MethodSpec` named k_<file name>_method: its name, a one-line summary with its paper, its
// parameters (name, type, default, range, unit, description), the stages it times, and the
// function that runs it. The build lists those files (core/CMakeLists.txt), so adding a method
// touches its own file and its test. The CLI's flags and help, the service's parameter parsing
// and GET /v1/info, and proto/tables.schema.json are all read from this table.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "denoise/run_control.h"
#include "mesh/tri_mesh.h"
#include "util/status.h"

namespace md {

enum class ParamType { kInteger, kNumber };

struct ParamSpec {
  std::string name;  // snake_case: the HTTP field; the CLI flag is --name with '-' for '_'
  ParamType type = ParamType::kNumber;
  double default_value = 0;
  double min = 0, max = 0;
  bool min_exclusive = false, max_exclusive = false;
  std::string unit;         // "degrees", "passes", "x mean edge length", ... ("" for a pure number)
  std::string description;  // one line
};

// A method's parameters by name, every one present once resolve_params has run.
using ParamValues = std::map<std::string, double, std::less<>>;

using MethodRun =
    std::function<StatusOr<DenoiseResult>(const TriMesh&, const ParamValues&, const RunControl&)>;
// A rule between parameters that their ranges cannot say (taubin: mu < -lambda); may be empty.
using ParamCheck = std::function<Status(const ParamValues&)>;

struct MethodSpec {
  std::string name;     // "ntf", "bilateral-normal", ...
  std::string summary;  // one line, naming the paper
  bool is_default = false;
  // Every parameter, crease_angle among them (the §5 saliency of every method's output uses it).
  std::vector<ParamSpec> params;
  std::vector<std::string> stages;  // the named stages DenoiseResult::stages times, before "saliency"
  MethodRun run;                    // on a validated, welded mesh, with resolved values
  ParamCheck check;
};

// Every method, ordered by file name; exactly one has is_default.
const std::vector<const MethodSpec*>& all_methods();
const MethodSpec* find_method(std::string_view name);  // null when there is none of that name
const MethodSpec& default_method();
std::string method_names();  // "adaptive, amcf, ..." for messages

// The crease angle parameter every method lists, with what it does in that method.
ParamSpec crease_angle_param(std::string description);
const ParamSpec* find_param(const MethodSpec& method, std::string_view name);

// A value and a range as messages and help print them: "0.6307", "(0, 180)", "[0, 1000]".
std::string number_text(double value);
std::string range_text(const ParamSpec& param);

// Every parameter of `method` at its default.
ParamValues default_params(const MethodSpec& method);
// `text` as a value of `param`, range-checked. kUnprocessable names the parameter and its range.
StatusOr<double> parse_param(const ParamSpec& param, std::string_view text);
Status check_param(const ParamSpec& param, double value);
// The values `method` runs with: each given one (as a user typed it) parsed and checked, the
// others at their defaults, then the method's own rule. A name the method does not have is
// refused, saying which methods do have it.
StatusOr<ParamValues> resolve_params(const MethodSpec& method,
                                     const std::map<std::string, std::string, std::less<>>& given);
// The same for values already numbers (a stored job, a benchmark).
StatusOr<ParamValues> resolve_params(const MethodSpec& method, const ParamValues& given);

// A method of the table with resolved values: what a run is asked to do.
struct MethodRequest {
  const MethodSpec* method = nullptr;
  ParamValues values;
};
// `name` (the default method when empty) with `given` values checked and the rest at defaults.
StatusOr<MethodRequest> method_request(std::string_view name, const ParamValues& given = {});

// Runs `method` on a validated mesh with resolved `values` and computes the §5 saliency of its
// output with the crease angle when the method has not. Boundary and non-manifold vertices stay
// fixed in every method (ALGORITHM.md §7 says so for ntf), so methods compare on equal terms.
// With control.threads 0 (all cores), a mesh of fewer than kOneThreadBelowFaces triangles runs on
// one thread: its loops last tens of microseconds, and whenever another process takes a core
// from a second thread for a time slice the first waits for it (FanDisk beside a busy process:
// 0.07 s on one thread, 0.08-0.21 s on two; bench/speed --contended). Quiet, two threads saved
// 0.02 s of its 0.07 s. An explicit thread count is always honoured.
inline constexpr std::size_t kOneThreadBelowFaces = 50000;
StatusOr<DenoiseResult> denoise(const TriMesh& mesh, const MethodSpec& method, const ParamValues& values,
                                const RunControl& control = {});
inline StatusOr<DenoiseResult> denoise(const TriMesh& mesh, const MethodRequest& request,
                                       const RunControl& control = {}) {
  return denoise(mesh, *request.method, request.values, control);
}
// The saliency pass of denoise() on a result a method function returned directly.
StatusOr<DenoiseResult> add_saliency(StatusOr<DenoiseResult> result, double crease_angle_deg,
                                     const RunControl& control);

}  // namespace md
