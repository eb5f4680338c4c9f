// Prediction to BVH motion (SPEC step 11): the rig's own hierarchy, names, offsets and
// channel orders unchanged, a MOTION of T frames at the model's rate.
#pragma once
#include "motion/clip.hpp"
#include "learning/model.hpp"
#include "generation/retarget.hpp"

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
Motion curves_to_motion(const Rig& rig, const RowMatrix& curves, int model_frames, double fps,
                        const GenerateOptions& options);

/// The predicted joint positions of a rig (T frames x joints, normalised): the translation
/// channels of predict_curves().
std::vector<Vec3> predicted_positions(const RowMatrix& curves, int frames);

/// A walk model's predicted world positions of a rig (T frames x joints, normalised): the
/// parent-relative predictions put together from the model's hub path.
std::vector<Vec3> walk_positions(const Model& model, const Rig& rig, const RowMatrix& curves);

/// A walk for `rig` from a Method::walk model: predicted positions solved on the rig
/// (solve_walk) at the model's rate and cycle duration. `options.fps` and
/// `options.cycle_seconds` are taken from the model; `fps` > 0 is the written walk's rate
/// instead (the cycle lasts as long). Throws std::invalid_argument for a paper model.
Motion generate_walk(const Model& model, const Rig& rig, WalkOptions options, double fps = 0);

/// Predict and convert in one step (the paper's method).
Motion generate_motion(const Model& model, const Rig& rig, const GenerateOptions& options);

}  // namespace anyrig
