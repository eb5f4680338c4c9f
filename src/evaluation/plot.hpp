// Figures of the reproduction, drawn with cairo into PNG files: the animation curves of one
// skeleton, true beside generated (the paper's Fig. 1 and Fig. 5); the joints of every
// training skeleton in its reference pose coloured by cluster, front and side views (Fig. 3);
// the true and the generated skeleton at the same frames (Fig. 4). Files are written
// atomically (temporary name, then rename).
#pragma once
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "rig/skeleton.hpp"

namespace anyrig {

/// Six channels x T frames of every joint of one skeleton, true and generated.
struct CurveFigure {
  std::string title;                     ///< first line of the heading
  std::string subtitle;                  ///< second line (model, split, error)
  std::vector<std::string> joint_names;  ///< one per row of truth/predicted
  int frames = 0;                        ///< T
  double fps = 30.0;
  RowMatrix truth;      ///< joints x 6T, layout [tx ty tz rx ry rz] x T
  RowMatrix predicted;  ///< the same layout
};

/// Reference-pose joints of many skeletons with their cluster labels.
struct ClusterFigure {
  std::string title;
  std::string subtitle;
  std::vector<Vec3> points;  ///< normalised reference positions (height 1)
  std::vector<int> labels;   ///< cluster of each point
  int k = 0;
};

/// The true and the generated skeleton (world positions from the translation curves) at a
/// few frames.
struct PoseFigure {
  std::string title;
  std::string subtitle;
  std::vector<int> parents;  ///< parent of each joint, -1 for the root
  int frames = 0;            ///< T
  RowMatrix truth;           ///< joints x 6T (only the translation part is drawn)
  RowMatrix predicted;
  std::vector<int> show;     ///< frames to draw, left to right
  int centre = 0;            ///< joint each panel is centred on (the hub where joint 0 is a ground helper)
  double fps = 30.0;         ///< for the times in the panel titles
};

/// Lines over one x axis (foot height over time, say), with a legend.
struct SeriesFigure {
  std::string title;
  std::string subtitle;
  std::string xlabel, ylabel;
  struct Series {
    std::string name;
    std::vector<double> x, y;
    int colour = 0;       ///< palette index
    bool dashed = false;
  };
  std::vector<Series> series;
};

/// Each writes one PNG; throws InputError naming the path when it cannot be written.
void write_curve_figure(const std::string& path, const CurveFigure& f);
void write_cluster_figure(const std::string& path, const ClusterFigure& f);
void write_pose_figure(const std::string& path, const PoseFigure& f);
void write_series_figure(const std::string& path, const SeriesFigure& f);

}  // namespace anyrig
