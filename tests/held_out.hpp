// The model the rig tests walk with: the walk method trained on the CMU walks of every subject
// but 07, with 07_01 (its rig and its clip) held out, so that each test walks a rig whose
// walker the model never saw. Not part of the library.
#pragma once
#include "learning/model.hpp"
#include "rig/skeleton.hpp"

namespace anyrig::testing {

struct HeldOutCmu {
  Model model;   ///< default_train_options(Method::walk) on cmu-walk without subject 07, the CPU backend
  BvhFile clip;  ///< cmu-walk/07_01.bvh
};

/// Trained on the first call (seconds) and kept until the process ends; null where the real
/// data (data_dir() / "cmu-walk" / "07_01.bvh") is absent.
const HeldOutCmu* cmu_without_07();

}  // namespace anyrig::testing
