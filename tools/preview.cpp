#include "preview.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "preview_page.hpp"
#include "rig/bvh.hpp"
#include "rig/gltf.hpp"

namespace anyrig::cli {

namespace {

namespace fs = std::filesystem;

std::string three_js(const std::string& relative) {
  const fs::path p = fs::path(ANYRIG_THREE_JS_DIR) / relative;
  if (!fs::exists(p)) throw InputError(p.string(), 0, "three.js is missing: install Debian's libjs-three (tools/setup.sh)");
  return read_file(p);
}

// One walk for the page: its bytes, and for a BVH file the metres per unit of its rig (glTF is
// in metres). Reading it here also refuses a file the page could not play.
nlohmann::json page_file(const std::string& path) {
  nlohmann::json f = {{"name", fs::path(path).filename().string()}, {"scale", 1.0}};
  if (is_gltf_path(path)) {
    read_gltf(path);
    f["kind"] = "gltf";
  } else {
    const BvhFile b = read_bvh(path);
    f["kind"] = "bvh";
    // the OFFSET components that three.js's loader adds to position channels (page.html)
    nlohmann::json offsets = nlohmann::json::object();
    for (const Joint& j : b.skeleton.joints) {
      Vec3 o = Vec3::Zero();
      bool any = false;
      for (ChannelType c : j.channels)
        if (is_position(c)) o[channel_axis(c)] = j.offset[channel_axis(c)], any = true;
      if (any && o.squaredNorm() > 0) offsets[j.name] = {o.x(), o.y(), o.z()};
    }
    f["position_offsets"] = offsets;
    try {
      f["scale"] = metres_per_unit(make_rig(b.skeleton, &b.motion, b.source).reference.height);
    } catch (const InputError&) {  // a rig with no height to guess units from: as it is
    }
  }
  f["data"] = base64(read_file(path));
  return f;
}

void fill(std::string& page, const std::string& slot, const std::string& with) {
  const std::string key = "/*anyrig:" + slot + "*/";
  const auto at = page.find(key);
  if (at == std::string::npos) throw std::logic_error("preview page has no slot " + key);
  page.replace(at, key.size(), with);
}

}  // namespace

void write_preview(const std::string& html, const std::string& walk, const std::string& compare) {
  nlohmann::json data = {{"files", nlohmann::json::array({page_file(walk)})}};
  if (!compare.empty()) data["files"].push_back(page_file(compare));
  std::string text = data.dump();
  std::string safe;  // no '<' inside the script element: no "</script>" can end it early
  safe.reserve(text.size());
  for (char c : text) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
  std::string page = kPreviewPage;
  fill(page, "data", safe);  // before the scripts, whose text is not searched again
  fill(page, "loaders", three_js("examples/js/loaders/BVHLoader.js") + "\n" +
                            three_js("examples/js/loaders/GLTFLoader.js") + "\n" +
                            three_js("examples/js/controls/OrbitControls.js"));
  fill(page, "three", three_js("build/three.min.js"));
  write_file_atomic(html, page);
  progress("wrote " + html + " (a preview of " + walk + ": open it in a web browser)");
}

}  // namespace anyrig::cli
