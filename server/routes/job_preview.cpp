// GET /v1/jobs/{id}/preview.png: A picture of a succeeded job's result (color=class|saliency|plain,
// size=16..1024 pixels), drawn by the preview renderer and kept with the job while it is.
#include "api.h"
#include "route.h"

namespace mds {

namespace {

constexpr int kMinSize = 16, kMaxSize = 1024, kDefaultSize = 256;

md::Status parse_preview_query(const ApiRequest& r, md::PreviewOptions& picture) {
  for (const auto& [key, value] : r.fields) {
    if (r.fields.count(key) > 1)
      return md::InvalidInput("parameter " + key.substr(0, 40) + " is given more than once");
    if (key == "color") {
      const auto colour = md::preview_colour_from_name(value);
      if (!colour)
        return md::InvalidInput("parameter color must be class, saliency or plain, got '" +
                                value.substr(0, 40) + "'");
      picture.colour = *colour;
    } else if (key == "size") {
      const bool digits =
          !value.empty() && value.size() <= 4 && value.find_first_not_of("0123456789") == std::string::npos;
      const int size = digits ? std::stoi(value) : 0;
      if (size < kMinSize || size > kMaxSize)
        return md::InvalidInput("parameter size must be an integer from " + std::to_string(kMinSize) +
                                " to " + std::to_string(kMaxSize) + ", got '" + value.substr(0, 40) + "'");
      picture.size = size;
    } else {
      return md::InvalidInput("preview.png takes color and size, not " + key.substr(0, 40));
    }
  }
  return md::Status::Ok();
}

ApiResponse job_preview(Api& api, const ApiRequest& r) {
  md::PreviewOptions picture;
  picture.size = kDefaultSize;
  if (md::Status bad = parse_preview_query(r, picture); !bad.ok()) return status_response(bad, r.path);
  auto job = api.find_job(r);
  if (!job.ok()) return status_response(job.status(), r.path);
  if (job.value().state != JobState::kSucceeded)
    return problem_response(make_problem(409, std::string("the job is ") + state_name(job.value().state) +
                                                  "; its preview is drawn once it has succeeded"),
                            r.path);
  auto png = api.previews.render(job.value(), picture);
  if (!png.ok()) return status_response(png.status(), r.path);
  ApiResponse res;
  res.content_type = "image/png";
  res.body = std::move(png).value();
  res.headers = {{"Cache-Control", "private, max-age=3600"}};  // a result never changes
  return res;
}

}  // namespace

extern const RouteSpec k_job_preview_route;
const RouteSpec k_job_preview_route = {
    "GET", "/v1/jobs/{id}/preview.png", R"(/v1/jobs/([^/]+)/preview\.png)", job_preview, false, true, false};

}  // namespace mds
