// Prediction to BVH motion (SPEC step 11): the rig's own hierarchy, names, offsets and
// channel orders unchanged, a MOTION of T frames at the model's rate.
#pragma once
#include "clip.hpp"
#include "model.hpp"

namespace anyrig {

struct GenerateOptions {
  int frames = 0;  ///< frames to write; 0: the model's T. More than T repeats the cycle, the root carrying on.
  void check() const;
};

/// Channel values for `rig` from predicted curves (joints x 6T, the model's layout):
/// root position from the predicted root translation scaled back to the rig's units (ground
/// at y = 0, starting at x = z = 0, walking +Z), root rotation from the predicted root
/// rotation turned back through the reference orientation, every other rotation from its
/// predicted curve converted to the joint's own channel order; position channels of other
/// joints keep their OFFSET.
Motion curves_to_motion(const Skeleton& rig, const Reference& reference, const RowMatrix& curves,
                        int model_frames, double fps, const GenerateOptions& options);

/// Predict and convert in one step.
Motion generate_motion(const Model& model, const Skeleton& rig, const Reference& reference,
                       const GenerateOptions& options);

}  // namespace anyrig
