// libFuzzer target for the model reader: anyrig::load_model on arbitrary bytes (written to a
// temporary file, since load_model reads a path). Refusing the input with an InputError is the
// expected answer; any other exception, a crash or a sanitizer report (such as a float-to-int
// cast that overflows) is a finding. A model it accepts must save and load again.
// Built by ANYRIG_FUZZ (clang, libFuzzer); replay.cpp runs it over saved inputs in every build.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "learning/model.hpp"

namespace {

// One scratch file per process, removed at exit.
struct Scratch {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("anyrig-fuzz-model-" + std::to_string(::getpid()) + ".json");
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Scratch scratch;
  anyrig::write_file_atomic(scratch.path, std::string_view(reinterpret_cast<const char*>(data), size));
  anyrig::Model model;
  try {
    model = anyrig::load_model(scratch.path);
  } catch (const anyrig::InputError&) {
    return 0;
  }
  anyrig::save_model(scratch.path, model);
  const anyrig::Model again = anyrig::load_model(scratch.path);
  if (again.k() != model.k() || again.frames != model.frames) {
    std::fprintf(stderr, "fuzz_model: an accepted model does not load back as the same shape\n");
    std::abort();
  }
  return 0;
}
