// GET /ui/{file}: The page's scripts, styles and the three.js files it imports, from the binary.
#include "api.h"
#include "route.h"
#include "ui_assets.h"

namespace mds {

namespace {

// The bytes of an embedded file, sent as they are in the binary (no copy).
class EmbeddedSource final : public ByteSource {
 public:
  explicit EmbeddedSource(std::string_view bytes) : bytes_(bytes) {}
  std::size_t size() const override { return bytes_.size(); }
  bool read(std::size_t offset, std::size_t n, std::string& out) const override {
    if (offset > bytes_.size()) return false;
    out.append(bytes_.substr(offset, n));
    return true;
  }

 private:
  std::string_view bytes_;
};

ApiResponse ui_asset(Api&, const ApiRequest& r) { return ui_asset_response(r.id, r); }

}  // namespace

ApiResponse ui_asset_response(const std::string& name, const ApiRequest& r) {
  const UiAsset* asset = find_ui_asset(name);
  if (!asset) return status_response(md::NotFound("the page has no file " + name.substr(0, 80)), r.path);
  ApiResponse res;
  // Revalidated on every load (the same URL gets new bytes with a new build), 304 when unchanged.
  res.headers = {{"ETag", asset->etag},
                 {"Cache-Control", "no-cache"},
                 {"X-Content-Type-Options", "nosniff"},
                 {"X-Frame-Options", "DENY"},
                 {"Referrer-Policy", "no-referrer"}};
  if (r.header("if-none-match") == asset->etag) {
    res.status = 304;
    res.content_type.clear();
    return res;
  }
  res.content_type = asset->content_type;
  res.source = std::make_shared<EmbeddedSource>(asset->bytes);
  return res;
}

extern const RouteSpec k_ui_asset_route;
const RouteSpec k_ui_asset_route = {"GET", "/ui/{file}", R"(/ui/([A-Za-z0-9_./-]+))", ui_asset, false,
                                    false, true};

}  // namespace mds
