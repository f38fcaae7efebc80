#pragma once
// What an active stereo depth camera (an Intel RealSense D435-like pair) makes of the exact
// z-depth image: disparity noise that grows with z^2, the occlusion shadow beside near edges, no
// depth nearer than its minimum range or past its cutoff, range dropouts, holes on grazing
// surfaces and at random, false-near speckles, and the depth unit. Applied to an image that
// DepthCamera rendered (camera.stereo, world::StereoDepthConfig in camera.hpp); the parameters
// and their sources are in docs/reference.md.
#include <vector>

#include "saga/core/random.hpp"
#include "saga/world/camera.hpp"

namespace saga::world {

// The standard deviation of the depth at z (m) for focal length fx (px).
double stereo_depth_sigma(const StereoDepthConfig& c, double fx, double z);

// Pixels (row-major) the second imager cannot see: a pixel is in the shadow when a pixel to its
// right, nearer, lands to its left in the second image (column u - fx B / z). O(width) a row.
std::vector<bool> stereo_shadow(const DepthImage& img, double fx, double baseline_m);

// Pixels whose surface (the normal from the neighbouring pixels' back-projected points) is seen at
// more than limit_deg from its normal. Pixels without a continuous neighbour on both axes are kept.
std::vector<bool> grazing_pixels(const DepthImage& img, const CameraIntrinsics& k, double limit_deg);

// The measured image, in place: the shadow and the grazing holes from the exact image, then per
// pixel the range limits, the noise, the dropouts, the holes, the speckles and the depth unit,
// every random part from `rng`.
void apply_stereo_errors(const StereoDepthConfig& c, const CameraIntrinsics& k, DepthImage& img, Rng& rng);

}  // namespace saga::world
