// InLoc's database side: per-cutout 3D points (`<cutout>.jpg.mat`, variable
// XYZcut, H x W x 3 in the scan frame, NaN = no point; MATLAB v5 files read
// with matio) and per-scan alignments (`database/alignments/<floor>/
// transformations/<building>_trans_<scan>.txt`, lines 8-11 = the 4x4
// P_after_GICP taking scan coordinates to the global frame).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sceneglue {

struct CutoutXYZ {
  int height = 0, width = 0;
  std::vector<float> xyz;  // [H x W x 3], row-major; NaN where the scan has no point

  // Bilinear interpolation at pixel (x, y) (pixel centres at integers, as
  // align_corners sampling), nearest pixel where a bilinear corner is NaN;
  // nullopt outside the image or where the point is NaN.
  std::optional<Eigen::Vector3d> Sample(double x, double y) const;
};

// Throws Error naming the file when it is not a MAT file with a numeric
// H x W x 3 XYZcut.
CutoutXYZ ReadCutoutXYZ(const std::string& mat_path, const std::string& variable = "XYZcut");
// For tests and fake datasets: writes a MATLAB v5 file with one variable.
void WriteCutoutXYZ(const std::string& mat_path, const CutoutXYZ& cutout, const std::string& variable = "XYZcut");

// `database/cutouts/DUC1/024/DUC_cutout_024_0_0.jpg` ->
// `database/alignments/DUC1/transformations/DUC_trans_024.txt` (building =
// the first three letters of the file name).
std::string ScanAlignmentPath(const std::string& cutout_name);
// Reads the 4x4 P_after_GICP from lines `first_line`..`first_line+3` (1-based).
Eigen::Matrix4d ReadScanTransform(const std::string& path, int first_line = 8);

}  // namespace sceneglue
