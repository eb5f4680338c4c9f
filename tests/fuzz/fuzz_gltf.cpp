// libFuzzer target for the glTF reader: anyrig::parse_gltf on arbitrary bytes (GLB or JSON).
// Refusing the input with an InputError is the expected answer to garbage; any other
// exception, a crash or a sanitizer report is a finding. A file the reader accepts must also
// write back (format_gltf, its rest pose as a one-key animation) and read back as a rig of
// the same joints, since generate writes into what it reads.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "core/error.hpp"
#include "rig/gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  anyrig::GltfRig rig;
  try {
    rig = anyrig::parse_gltf(bytes, "fuzz.glb", "/nonexistent-fuzz-dir");
  } catch (const anyrig::InputError&) {
    return 0;
  }
  anyrig::Motion rest;
  rest.frames = 1;
  rest.channels = rig.file.skeleton.channel_count();
  rest.values.assign(rest.channels, 0.0);
  for (int a = 0; a < 3; ++a) rest.values[a] = rig.file.skeleton.joints[0].offset[a];
  std::string written;
  try {
    written = anyrig::format_gltf(rig, rest, anyrig::GltfAnimationOptions{}, true);
  } catch (const anyrig::InputError&) {  // an external image that is not there
    return 0;
  }
  const anyrig::GltfRig again = anyrig::parse_gltf(written, "again.glb", "/nonexistent-fuzz-dir");
  if (again.file.skeleton.size() != rig.file.skeleton.size()) {
    std::fprintf(stderr, "fuzz_gltf: an accepted file does not read back as the same rig\n");
    std::abort();
  }
  return 0;
}
