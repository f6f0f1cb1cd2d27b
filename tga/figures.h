// The experiment's figures (cairo): each drawn once to PNG and to SVG.
#pragma once
#include <string>

#include "tga/experiment.h"

namespace tga {

struct Figure {
  std::string png, svg;  // file contents
};

// Fig. 11: captured vs fixed vs variability trajectories of one joint
// (default the right wrist, joint 19) over `cycles` cycles, one panel per
// resolution, cycle boundaries marked; the joint's height relative to the
// body centroid, mm, against time, s.
Figure trajectory_figure(const ExperimentResult& e, int joint = kRightWrist, int cycles = 4);

// Fig. 6: a joint's point cloud per metric class before and after LDA
// discrimination, and the class spheres, projected on the cloud's two
// principal axes (mm).
Figure point_cloud_figure(const Recording& tga20, const MetricGrid& grid, int joint, const std::string& title);

}  // namespace tga
