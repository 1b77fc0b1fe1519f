#pragma once
// The first half of the RGB-D upper-body detector (upper_body_detector.hpp): the ground plane
// and the regions of interest (Jafari et al. ICRA 2014; the STRANDS upper_body_detector's
// ComputeFreespace, PreprocessROIs and ROI::GetRegion2D).
//
// Ground plane: fixed, from the CameraMount, as the STRANDS fixed_gp (a plane at the
// camera's height, turned by its tilt). CameraGround gives every optical-frame point its height
// above the floor and its position on the floor in the camera's ground frame: lateral (right of
// the camera's heading, as the optical x axis), forward (along the heading), both from the
// camera's foot on the floor. The reference bins camera x and z directly, which is the same for
// a level camera and wrong for a tilted one.
//
// ROIs, one pass over the image and one over the occupied pixels:
//   1. points: pixels with min_depth_m < z < max_depth_m;
//   2. occupancy histogram over (lateral, forward), bins_per_m over [min_x, max_x] × [min_z,
//      max_z], of the points with height in (min_point_height_m, max_point_height_m), each adding
//      its depth z (which offsets the fall of point density with range); separable Gaussian
//      smoothing (sigma 2 bins, 13 taps, zero outside); occupied where >= the threshold;
//   3. 8-connected components of at least region_size_threshold bins are the ROIs; the points in
//      a ROI's bins give its extent;
//   4. a ROI is kept when its highest point is in (min_height_m, max_height_m) above the floor
//      and its nearest point is less than distance_range_accepted_detections_m ahead;
//   5. its image box: the columns of its points, from the row of its highest point to the image
//      of its lowest point's foot on the floor (so that a person cut by the image bottom or
//      hidden below the waist keeps the box height of a whole person), widened by
//      inc_width_ratio (and inc_height_ratio), clipped to the image.
//
// Threshold and resolution: a 5 cm bin of a surface at depth z holds ≈ (0.05·fx/z)·(h·fy/z)
// points, so the bin sums scale with fx·fy. The threshold used is freespace_threshold ·
// fx·fy / freespace_threshold_focal_px², with freespace_threshold (500) meant for a 640×480
// Kinect (fx = fy ≈ 525 px). A 320×240 image of the same camera gets a quarter of it. (The
// reference's Kinect v2 configuration, 512×424 at fx ≈ 365 px, uses 200; this rule gives 242.)
//
// Range: the map's peak for a person falls with 1/z, so with the default threshold a painted
// 0.5 m wide adult stops forming a ROI of region_size_threshold bins at about 6 m, short of the
// 7 m limits.
//
// Simplified from the reference: the range test uses the ROI's nearest point (the reference
// subtracts half the ROI's lateral bin extent from its forward bin centre); the depth band is the
// extent of the ROI's points along the optical axis (the reference takes the ROI's forward bin
// extent, which smoothing widens); the box's left and right are the columns of the ROI's
// leftmost and rightmost pixels (the reference projects the points of least and greatest x).
//
// Owned by one thread: UpperBodyRoiFinder holds scratch buffers reused per frame.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "motl/core/depth_image.hpp"
#include "motl/core/detection.hpp"
#include "motl/core/upper_body_template.hpp"

namespace motl {

// The floor as the camera sees it. Ground coordinates: (lateral right, height up, forward).
class CameraGround {
 public:
  explicit CameraGround(const CameraMount& mount);

  Eigen::Vector3d ground_from_optical(const Eigen::Vector3d& p) const { return g_ * p + offset_; }
  Eigen::Vector3d optical_from_ground(const Eigen::Vector3d& g) const { return g_.transpose() * (g - offset_); }
  double height_m(const Eigen::Vector3d& p) const { return g_.row(1).dot(p) + offset_.y(); }
  Eigen::Vector3d robot_from_optical(const Eigen::Vector3d& p) const { return robot_optical_ * p + position_; }
  Eigen::Vector3d robot_from_ground(const Eigen::Vector3d& g) const { return robot_from_optical(optical_from_ground(g)); }

  // The plane as the reference's GroundPlane message: height = normal·p + offset, optical frame.
  Eigen::Vector3d normal() const { return g_.row(1).transpose(); }
  double offset_m() const { return offset_.y(); }
  // Rows: lateral, height, forward directions in the optical frame.
  const Eigen::Matrix3d& rotation() const { return g_; }

 private:
  Eigen::Matrix3d robot_optical_;  // optical → robot rotation
  Eigen::Vector3d position_;       // camera in the robot frame
  Eigen::Matrix3d g_;              // optical → ground rotation
  Eigen::Vector3d offset_;         // (0, camera height, 0)
};

struct UpperBodyRoiOptions {
  double min_depth_m = 0.1;             // the point cloud's near limit
  double max_depth_m = 7.0;             // freespace_max_depth_to_cons
  double bins_per_m_x = 20.0;           // freespace_scaleX
  double bins_per_m_z = 20.0;           // freespace_scaleZ
  double min_x_m = -3.0;                // freespace_minX (lateral)
  double max_x_m = 3.0;                 // freespace_maxX
  double min_z_m = 0.0;                 // freespace_minZ (forward)
  double max_z_m = 7.0;                 // freespace_maxZ
  double min_point_height_m = 0.1;      // points counted in the histogram (ComputeFreespace)
  double max_point_height_m = 2.5;
  double smoothing_sigma_bins = 2.0;    // getGaussian1D(2, 3)
  double smoothing_precision = 3.0;
  double freespace_threshold = 500.0;   // at freespace_threshold_focal_px, see above
  double freespace_threshold_focal_px = 525.0;
  int region_size_threshold = 10;       // bins
  double min_height_m = 1.0;            // of a ROI's highest point
  double max_height_m = 2.1;
  double distance_range_accepted_detections_m = 7.0;
  double inc_width_ratio = 0.2;
  double inc_height_ratio = 0.0;
};

enum class UpperBodyRoiStatus : std::uint8_t { kAccepted, kTooLow, kTooHigh, kTooFar, kOutsideImage };

// One connected component of the occupancy map.
struct UpperBodyRoi {
  int min_x_bin = 0, max_x_bin = 0, min_z_bin = 0, max_z_bin = 0;
  int area_bins = 0;
  std::size_t point_count = 0;
  double top_height_m = 0.0;  // highest point above the floor
  double near_m = 0.0;        // forward distance of the nearest point
  UpperBodyRegion region;     // image box and depth band (step 5); meaningful when kAccepted
  Box3 box_m;                 // extent of its points, robot frame
  UpperBodyRoiStatus status = UpperBodyRoiStatus::kAccepted;
};

class UpperBodyRoiFinder {
 public:
  // Throws std::invalid_argument when an option is out of range (bins per metre, smoothing
  // precision, threshold or its focal length not positive; an empty histogram extent; depth,
  // point height or ROI height limits out of order; accepted range not positive) or the mount is
  // not finite.
  UpperBodyRoiFinder(CameraMount mount, UpperBodyRoiOptions options = {});

  // Every ROI of the image (rejected ones with their status), in label order (by forward bin,
  // then lateral bin, of their first bin). Throws std::invalid_argument for an inconsistent image
  // (check_depth_image); an empty image has no ROIs.
  void find(const DepthImage& image, std::vector<UpperBodyRoi>& rois);

  // The smoothed occupancy map of the last find() (row = forward bin, column = lateral bin).
  const std::vector<float>& occupancy() const { return smoothed_; }
  int x_bins() const { return x_bins_; }
  int z_bins() const { return z_bins_; }
  double threshold_used() const { return threshold_used_; }

  const CameraGround& ground() const { return ground_; }
  const UpperBodyRoiOptions& options() const { return options_; }

 private:
  // What the points of one ROI span (step 3).
  struct Extent {
    std::size_t count = 0;
    int min_u = 0, max_u = 0, top_v = 0;
    float top_h = 0, low_h = 0, low_lateral = 0, low_forward = 0;
    float min_lateral = 0, max_lateral = 0, min_forward = 0, max_forward = 0;
    float min_z = 0, max_z = 0;
  };

  void prepare_rays(const DepthImage& image);
  void histogram(const DepthImage& image);
  void smooth();
  void label(std::vector<UpperBodyRoi>& rois);
  void measure(const DepthImage& image);
  void accept(const DepthImage& image, UpperBodyRoi& roi, const Extent& e) const;

  CameraGround ground_;
  UpperBodyRoiOptions options_;
  int x_bins_ = 0, z_bins_ = 0;
  double step_x_ = 0.0, step_z_ = 0.0;
  double threshold_used_ = 0.0;
  std::vector<float> taps_;
  // Rays: the ground coordinates of pixel (u, v) at depth 1 are (col_x_, col_y_, col_z_)[u] + row_[v].
  int ray_width_ = -1, ray_height_ = -1;
  CameraIntrinsics ray_k_;
  std::vector<float> col_x_, col_y_, col_z_;
  std::vector<Eigen::Vector3f> row_;
  std::vector<std::int32_t> bin_of_pixel_;  // -1: not in the histogram
  std::vector<float> occupancy_, smoothed_;
  std::vector<std::int32_t> labels_;        // per bin: 0 free, ROI index + 1
  std::vector<std::int32_t> stack_;
  std::vector<Extent> extents_;
};

}  // namespace motl
