// Minimal absolute pose from three 2D-3D correspondences (Grunert's
// formulation): the depths along the three bearing vectors follow from the
// law of cosines; eliminating them gives a quartic whose real roots are the
// candidate poses (up to four).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3d.h"

namespace sceneglue {

// `bearings` are unit viewing directions in the camera frame, `points` the
// matching world points. Returns every real, physically valid solution
// (positive depths) as cam_from_world; empty for degenerate input.
std::vector<Rigid3d> SolveP3P(const Eigen::Vector3d bearings[3], const Eigen::Vector3d points[3]);

}  // namespace sceneglue
