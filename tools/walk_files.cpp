#include "walk_files.hpp"

#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "rig/bvh.hpp"

namespace anyrig::cli {

namespace fs = std::filesystem;

RigInput read_rig_input(const std::string& path) {
  RigInput in;
  if (is_gltf_path(path)) {
    auto g = std::make_shared<GltfRig>(read_gltf(path));
    in.file = g->file;
    in.gltf = std::move(g);
  } else {
    in.file = read_bvh(path);
  }
  return in;
}

Rig make_rig(const RigInput& input, ReferenceMode mode, const RoleOverrides* overrides) {
  return anyrig::make_rig(input.file.skeleton, &input.file.motion, input.file.source, mode, overrides,
                          input.gltf ? &input.gltf->mesh : nullptr);
}

bool writes_gltf(const std::string& path) { return is_gltf_path(path); }

void write_walk(OutputSet& outputs, const std::string& path, const RigInput& input, const Rig& rig, const Motion& motion) {
  if (!writes_gltf(path)) {
    write_bvh(outputs, path, input.file.skeleton, motion);
    return;
  }
  GltfAnimationOptions o;
  o.travel_joint = root_motion_joint(rig);
  if (input.gltf) {
    write_gltf(outputs, path, *input.gltf, motion, o);
  } else {
    const GltfRig made = gltf_from_skeleton(input.file.skeleton, input.file.source, metres_per_unit(rig.reference.height));
    write_gltf(outputs, path, made, motion, o);
  }
}

int generate_folder(const std::string& rig_dir, const std::string& out_dir,
                    const std::function<int(const std::string&, const std::string&)>& one, nlohmann::json& summary) {
  const std::vector<fs::path> rigs = list_files({rig_dir}, {".bvh", ".gltf", ".glb"});
  fs::create_directories(out_dir);
  summary = nlohmann::json::array();
  int failed = 0;
  for (const fs::path& rig : rigs) {
    const std::string out = (fs::path(out_dir) / (rig.stem().string() + "_walk" + rig.extension().string())).string();
    try {
      one(rig.string(), out);
      summary.push_back({{"rig", rig.string()}, {"output", out}});
    } catch (const std::exception& e) {  // InputError, or a rig a stage refuses: report it, go on
      const std::string what = e.what();
      std::cerr << "anyrig: " << (what.find(rig.string()) == std::string::npos ? rig.string() + ": " : "") << what << "\n";
      summary.push_back({{"rig", rig.string()}, {"error", e.what()}});
      ++failed;
    }
  }
  std::printf("%zu of %zu rig(s) written to %s%s\n", rigs.size() - failed, rigs.size(), out_dir.c_str(),
              failed ? "; the others failed (above)" : "");
  return failed ? 1 : 0;
}

}  // namespace anyrig::cli
