// A picture of a meshdenoise output for reports and thumbnails (GET /v1/jobs/{id}/preview.png):
// every part drawn together from one camera, coloured by the feature classes the file carries,
// by its saliency triples, or plain. The colours are the page's (ui/viewer.js).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "io/mesh_io.h"
#include "util/status.h"

namespace md {

enum class PreviewColour { kClass, kSaliency, kPlain };
std::optional<PreviewColour> preview_colour_from_name(std::string_view name);  // class, saliency, plain

struct PreviewOptions {
  int size = 256;  // the square picture's side in pixels
  PreviewColour colour = PreviewColour::kClass;
};

// The PNG of `doc`. Class and saliency colouring need the file's _FEATURE_CLASS / _SALIENCY
// (kUnprocessable when a part has neither).
StatusOr<std::string> render_preview(const MeshDocument& doc, const PreviewOptions& options);

}  // namespace md
