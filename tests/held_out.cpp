#include "held_out.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "learning/train.hpp"
#include "motion/clip.hpp"
#include "rig/bvh.hpp"
#include "test_support.hpp"

namespace anyrig::testing {

const HeldOutCmu* cmu_without_07() {
  static const std::unique_ptr<HeldOutCmu> held = []() -> std::unique_ptr<HeldOutCmu> {
    const std::filesystem::path dir = data_dir() / "cmu-walk";
    if (!std::filesystem::exists(dir / "07_01.bvh")) return nullptr;
    std::vector<std::string> paths;
    for (const std::filesystem::path& p : list_bvh_files({dir.string()}))
      if (subject_of(p.string()) != "07") paths.push_back(p.string());
    const TrainOptions o = default_train_options(Method::walk);
    const std::vector<Clip> clips = load_clips(paths, o.clip);
    auto compute = make_compute("cpu");
    return std::make_unique<HeldOutCmu>(HeldOutCmu{train_model(clips, o, *compute), read_bvh(dir / "07_01.bvh")});
  }();
  return held.get();
}

}  // namespace anyrig::testing
