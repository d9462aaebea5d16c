// What a client asks of a job: the method with every parameter's value, the output format and
// its options. Parsed and range-checked from query or form fields, and read back from a record.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "denoise/method_registry.h"
#include "io/mesh_io.h"

namespace mds {

struct JobParams {
  md::MethodRequest method;                      // resolved: every parameter of the method has its value
  md::MeshFormat output = md::MeshFormat::kGlb;  // default: the input's format
  bool draco = false;                            // compress glTF output (KHR_draco_mesh_compression)
  std::size_t max_vertices = 0;  // this job's limit (POST /v1/denoise has its own); 0: the server's

  JobParams();                     // the default method at its defaults
  nlohmann::json to_json() const;  // the API's view: method, output, draco and every parameter's value
  // to_json() plus max_vertices: what a store keeps, read back by from_json.
  nlohmann::json to_stored_json() const;
  static std::optional<JobParams> from_json(const nlohmann::json& j);
};

// Parses `fields` (query and form parameters) for an input of `input_format`: `method`,
// `output`, `draco`, and any parameter of the method by its name in the method table. Unknown
// fields and values out of range are kUnprocessable (422), a field given twice kInvalidInput
// (400), each naming the field.
md::StatusOr<JobParams> parse_params(const std::multimap<std::string, std::string>& fields,
                                     md::MeshFormat input_format);

}  // namespace mds
