// Writes the rig classes of tests/rig_classes (Mixamo, Unreal, Rigify, VRoid, Blender's
// exporter) rewritten from a CMU-named clip into a folder, one BVH each, so that a walk made
// for them can be looked at in a client: `write_rig_classes SOURCE.bvh OUT_DIR`, then
// `anyrig generate --rig OUT_DIR/rigify.bvh --preview rigify.html ...`. A test helper, built
// with the tests (the classes are test fixtures, not a feature of anyrig).
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "rig/bvh.hpp"
#include "rig_classes.hpp"

using namespace anyrig;
using namespace anyrig::testing;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SOURCE.bvh OUT_DIR (SOURCE with the CMU joint names)\n", argv[0]);
    return 2;
  }
  try {
    const BvhFile source = read_bvh(argv[1]);
    const std::filesystem::path dir = argv[2];
    std::filesystem::create_directories(dir);
    struct Variant {
      RigClass c;
      RigClassOptions options;
      std::string suffix;
    };
    RigClassOptions a_pose, z_up, metres;
    a_pose.a_pose = true;
    z_up.z_up = true;
    for (const Variant& v : {Variant{RigClass::mixamo, {}, ""}, Variant{RigClass::mixamo, a_pose, "_a_pose"},
                             Variant{RigClass::unreal, {}, ""}, Variant{RigClass::rigify, z_up, "_z_up"},
                             Variant{RigClass::vroid, {}, ""}, Variant{RigClass::vroid, a_pose, "_a_pose"},
                             Variant{RigClass::blender, z_up, "_z_up"}}) {
      const BvhFile rig = rewrite_as(source, v.c, v.options);
      const std::filesystem::path out = dir / (std::string(rig_class_name(v.c)) + v.suffix + ".bvh");
      write_bvh(out, rig.skeleton, rig.motion);
      std::printf("wrote %s (%d joints)\n", out.string().c_str(), rig.skeleton.size());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "write_rig_classes: %s\n", e.what());
    return 1;
  }
  return 0;
}
