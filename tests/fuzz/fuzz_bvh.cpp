// libFuzzer target for the BVH reader: anyrig::parse_bvh on arbitrary bytes. Refusing the input
// with an InputError is the expected answer to garbage; any other exception, a crash or a
// sanitizer report is a finding. A file the reader accepts must also write out (format_bvh)
// and read back as the same rig and motion shape, since anyrig writes what it reads.
// Built by ANYRIG_FUZZ (clang, libFuzzer); replay.cpp runs it over saved inputs in every build.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "core/error.hpp"
#include "rig/bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  anyrig::BvhFile file;
  try {
    file = anyrig::parse_bvh(text, "fuzz.bvh");
  } catch (const anyrig::InputError&) {
    return 0;
  }
  const anyrig::BvhFile again = anyrig::parse_bvh(anyrig::format_bvh(file.skeleton, file.motion), "again.bvh");
  if (again.skeleton.size() != file.skeleton.size() || again.motion.frames != file.motion.frames ||
      again.motion.channels != file.motion.channels) {
    std::fprintf(stderr, "fuzz_bvh: an accepted file does not read back as the same shape\n");
    std::abort();
  }
  return 0;
}
