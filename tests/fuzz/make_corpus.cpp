// Writes the seed corpus of the fuzz targets: OUT/bvh/ (short procedural walks on several rigs,
// and small hand-written files in the spellings docs/BVH.md accepts) and OUT/model/ (tiny
// models of both methods trained on procedural walks) and OUT/gltf/ (the procedural rigs as
// GLB and glTF JSON, with a few frames of walk). Everything comes from the procedural
// generator, so no data is downloaded or copied. Usage: fuzz_corpus OUT
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "core/fileio.hpp"
#include "learning/train.hpp"
#include "rig/bvh.hpp"
#include "rig/gltf.hpp"
#include "synthesis/synth.hpp"

namespace fs = std::filesystem;
using namespace anyrig;

namespace {

// Small files in the reader's less common spellings: End Site names, position channels on a
// child, braces on one line, CRLF, a rig with no motion.
const char* const kHandWritten[] = {
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Leg\n  {\n    OFFSET 0 -1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n"
    "      OFFSET 0 -1 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 1 0 0 0 0 10 0 0\n"
    "0 1.1 0.1 5 -0 1e-3 -10 2.5E+01 .5\n",
    "HIERARCHY\r\nROOT mixamorig:Hips { OFFSET 0 90 0 CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\r\n"
    "JOINT Left Arm { OFFSET 10 0 0 CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\r\n"
    "End Site Hand { OFFSET 5 0 0 } } }\r\nMOTION\r\nFrames:1\r\nFrame Time:.0083333\r\n"
    "0 90 0 0 0 0 0 0 0 +1 2 3\r\n",
    "HIERARCHY\nROOT Root\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\n",
    "HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\nMOTION\nFrames: 0\n",
};

void write_models(const std::vector<SynthClip>& walks, const fs::path& dir) {
  const auto compute = make_cpu_compute();
  for (const Method method : {Method::paper, Method::walk}) {
    TrainOptions o = default_train_options(method);
    o.frames = 4;  // a small model: theta is (features + 1) x 6 x frames per cluster
    o.kmeans.k = 2;
    o.threads = 1;
    std::vector<Clip> clips;
    for (const auto& w : walks) clips.push_back(prepare_clip(w.bvh, o.clip));
    save_model(dir / (std::string(method_name(method)) + ".json"), train_model(clips, o, *compute));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_corpus OUT\n");
    return 2;
  }
  try {
    const fs::path out = argv[1];
    fs::create_directories(out / "bvh");
    fs::create_directories(out / "model");
    fs::create_directories(out / "gltf");
    int n = 0;
    for (const char* text : kHandWritten) write_file_atomic(out / "bvh" / ("hand" + std::to_string(n++) + ".bvh"), text);
    for (int i = 0; i < 4; ++i) {  // a twentieth of a second of each rig: a few frames
      const SynthClip c = synth_clip(7, i, 0.05);
      write_bvh(out / "bvh" / (c.name + ".bvh"), c.bvh.skeleton, c.bvh.motion);
      const GltfRig g = gltf_from_skeleton(c.bvh.skeleton, c.name, 0.01);
      for (const bool binary : {true, false})
        write_file_atomic(out / "gltf" / (c.name + (binary ? ".glb" : ".gltf")),
                          format_gltf(g, c.bvh.motion, GltfAnimationOptions{}, binary));
    }
    std::vector<SynthClip> walks;
    for (int i = 0; i < 3; ++i) walks.push_back(synth_clip(7, i, 2.5));  // long enough for gait cycles
    write_models(walks, out / "model");
    std::printf("fuzz_corpus: wrote %s/bvh, model and gltf\n", out.string().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
