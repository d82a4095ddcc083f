#include "localization/inloc_dataset.h"

#include <matio.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "util/error.h"

namespace sceneglue {
namespace {

struct MatFile {
  explicit MatFile(mat_t* m) : mat(m) {}
  ~MatFile() {
    if (mat) Mat_Close(mat);
  }
  mat_t* mat;
};

struct MatVariable {
  explicit MatVariable(matvar_t* v) : var(v) {}
  ~MatVariable() {
    if (var) Mat_VarFree(var);
  }
  matvar_t* var;
};

}  // namespace

std::optional<Eigen::Vector3d> CutoutXYZ::Sample(double x, double y) const {
  if (!(x >= 0 && y >= 0 && x <= width - 1 && y <= height - 1)) return std::nullopt;
  auto at = [&](int r, int c) {
    const float* p = &xyz[(static_cast<size_t>(r) * width + c) * 3];
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  const int x0 = std::min(static_cast<int>(x), width - 2 < 0 ? 0 : width - 2);
  const int y0 = std::min(static_cast<int>(y), height - 2 < 0 ? 0 : height - 2);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const double ax = x - x0, ay = y - y0;
  const Eigen::Vector3d p00 = at(y0, x0), p01 = at(y0, x1), p10 = at(y1, x0), p11 = at(y1, x1);
  const Eigen::Vector3d bilinear = (1 - ay) * ((1 - ax) * p00 + ax * p01) + ay * ((1 - ax) * p10 + ax * p11);
  if (bilinear.allFinite()) return bilinear;
  const Eigen::Vector3d nearest = at(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x)));
  if (nearest.allFinite()) return nearest;
  return std::nullopt;
}

CutoutXYZ ReadCutoutXYZ(const std::string& mat_path, const std::string& variable) {
  MatFile file(Mat_Open(mat_path.c_str(), MAT_ACC_RDONLY));
  SG_CHECK(file.mat, mat_path, ": cannot open as a MAT file");
  MatVariable var(Mat_VarRead(file.mat, variable.c_str()));
  SG_CHECK(var.var, mat_path, ": no variable ", variable);
  SG_CHECK(var.var->rank == 3 && var.var->dims[2] == 3, mat_path, ": ", variable, " must be H x W x 3, rank ",
           var.var->rank);
  SG_CHECK(!var.var->isComplex && (var.var->class_type == MAT_C_DOUBLE || var.var->class_type == MAT_C_SINGLE), mat_path,
           ": ", variable, " must be real double or single");
  CutoutXYZ cutout;
  cutout.height = static_cast<int>(var.var->dims[0]);
  cutout.width = static_cast<int>(var.var->dims[1]);
  const size_t h = cutout.height, w = cutout.width;
  cutout.xyz.resize(h * w * 3);
  // MATLAB arrays are column-major: element (r, c, k) at r + H * (c + W * k).
  for (size_t k = 0; k < 3; ++k)
    for (size_t c = 0; c < w; ++c)
      for (size_t r = 0; r < h; ++r) {
        const size_t src = r + h * (c + w * k);
        const double v = var.var->class_type == MAT_C_DOUBLE ? static_cast<const double*>(var.var->data)[src]
                                                             : static_cast<const float*>(var.var->data)[src];
        cutout.xyz[(r * w + c) * 3 + k] = static_cast<float>(v);
      }
  return cutout;
}

void WriteCutoutXYZ(const std::string& mat_path, const CutoutXYZ& cutout, const std::string& variable) {
  const size_t h = cutout.height, w = cutout.width;
  SG_CHECK(cutout.xyz.size() == h * w * 3, "cutout size mismatch for ", mat_path);
  std::vector<double> column_major(h * w * 3);
  for (size_t k = 0; k < 3; ++k)
    for (size_t c = 0; c < w; ++c)
      for (size_t r = 0; r < h; ++r) column_major[r + h * (c + w * k)] = cutout.xyz[(r * w + c) * 3 + k];
  MatFile file(Mat_CreateVer(mat_path.c_str(), nullptr, MAT_FT_MAT5));
  SG_CHECK(file.mat, mat_path, ": cannot create");
  size_t dims[3] = {h, w, 3};
  MatVariable var(Mat_VarCreate(variable.c_str(), MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims, column_major.data(), 0));
  SG_CHECK(var.var && Mat_VarWrite(file.mat, var.var, MAT_COMPRESSION_NONE) == 0, mat_path, ": cannot write ", variable);
}

std::string ScanAlignmentPath(const std::string& cutout_name) {
  std::vector<std::string> parts;
  std::stringstream stream(cutout_name);
  std::string part;
  while (std::getline(stream, part, '/')) parts.push_back(part);
  SG_CHECK(parts.size() >= 3 && parts.back().size() >= 3, "cutout name ", cutout_name,
           " is not database/cutouts/<floor>/<scan>/<name>");
  const std::string& floor = parts[parts.size() - 3];
  const std::string& scan = parts[parts.size() - 2];
  const std::string building = parts.back().substr(0, 3);
  return "database/alignments/" + floor + "/transformations/" + building + "_trans_" + scan + ".txt";
}

Eigen::Matrix4d ReadScanTransform(const std::string& path, int first_line) {
  std::ifstream file(path);
  SG_CHECK(file, path, ": cannot open the scan alignment");
  std::string line;
  Eigen::Matrix4d P;
  int number = 0, row = 0;
  while (row < 4 && std::getline(file, line)) {
    if (++number < first_line) continue;
    std::istringstream in(line);
    for (int c = 0; c < 4; ++c) SG_CHECK(in >> P(row, c), path, ":", number, ": expected 4 numbers of P_after_GICP");
    ++row;
  }
  SG_CHECK(row == 4, path, ": P_after_GICP needs lines ", first_line, "-", first_line + 3);
  return P;
}

}  // namespace sceneglue
