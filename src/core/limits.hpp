// The sizes anyrig accepts, in one place: every reader and every stage that allocates from a
// number it was given checks it against these before allocating, and refuses what is beyond
// them with a one-line error naming the file (or the option). docs/LIMITS.md lists them with
// the reasons and the messages. Each is far above any real rig, clip or model: the largest
// real rigs have about a hundred joints, real clips tens of thousands of frames.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

namespace anyrig::limits {

/// Bytes of one input file (a BVH file; read_file's default).
constexpr std::int64_t kMaxInputBytes = std::int64_t{1} << 30;  // 1 GiB
/// Bytes of one model file (its JSON is parsed whole into a tree several times its size).
constexpr std::int64_t kMaxModelBytes = std::int64_t{256} << 20;  // 256 MiB

/// Joints of one rig.
constexpr int kMaxJoints = 100000;
/// Joints of one rig that is trained on or scored (its joints seed up to as many k-means
/// clusters, whose cost grows with the square of the joint count).
constexpr int kMaxClipJoints = 1000;

#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
// The fuzz build (ANYRIG_FUZZ) defines this, as OSS-Fuzz does: the sizes below are cut so that
// an input within them is answered in well under libFuzzer's timeout under ASan and coverage,
// and the fuzzer spends its time on the readers' logic rather than on large allowed work.
// docs/LIMITS.md lists both sets.
constexpr int kMaxFrames = 20000;
constexpr std::int64_t kMaxMotionValues = 2000000;
constexpr std::int64_t kMaxPoses = 100000;
#else
/// Frames of one motion after resampling, of a model's T and of a written motion, and of a
/// glTF animation sampled at its key rate.
constexpr int kMaxFrames = 1000000;
/// Channel values (frames x channels) of a resampled or written motion.
constexpr std::int64_t kMaxMotionValues = 100000000;
/// Poses (frames x joints) of one prepared clip, one generated cycle or one sampled glTF
/// animation: each holds a position, a rotation and more per joint and frame.
constexpr std::int64_t kMaxPoses = 10000000;
#endif
/// Frames of one gait cycle time-normalised for training (the walk method's T, --gait-cycles).
constexpr int kMaxCycleFrames = 10000;

/// Frame rate of the common rate (--fps) and of a model, in frames per second.
constexpr double kMaxFps = 1000.0;
/// Duration of one gait cycle of a walk model, in seconds.
constexpr double kMaxCycleSeconds = 60.0;

/// Frame Time of a BVH file, in seconds (a rate between one frame an hour and a million a second).
constexpr double kMinFrameTime = 1e-6;
constexpr double kMaxFrameTime = 3600.0;

/// Children of one joint searched for a mirror-image pair of limbs (find_layout): the first
/// this many children whose branch is a chain of three joints or more.
constexpr int kMaxMirrorCandidates = 64;

/// Refuses (std::invalid_argument: a usage error) a motion to be written of more than
/// kMaxFrames frames or kMaxMotionValues channel values; `what` names what asked for it
/// ("--cycles 9 of 33 frames"), before anything is allocated.
inline void check_motion_size(std::int64_t frames, std::int64_t channels, const std::string& what) {
  if (frames > kMaxFrames)
    throw std::invalid_argument(what + ": " + std::to_string(frames) + " frames, more than the " +
                                std::to_string(kMaxFrames) + " anyrig writes (docs/LIMITS.md)");
  if (channels > 0 && frames > kMaxMotionValues / channels)
    throw std::invalid_argument(what + ": " + std::to_string(frames) + " frames x " + std::to_string(channels) +
                                " channels, more than the " + std::to_string(kMaxMotionValues) +
                                " values anyrig writes (docs/LIMITS.md)");
}

}  // namespace anyrig::limits
