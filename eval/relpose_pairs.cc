#include "eval/relpose_pairs.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "util/error.h"
#include "util/file_utils.h"
#include "util/text_lines.h"

namespace sceneglue {
namespace {

// |R^T R - I| and |det R - 1| beyond this: not a rotation (the files hold ~16 digits).
constexpr double kRotationTolerance = 1e-6;
// Distortion parameters smaller than this are taken as zero.
constexpr double kZeroDistortion = 1e-12;

double ParseNumber(const std::string& token, const std::string& path, size_t line, int column) {
  const std::optional<double> value = ParseFiniteDouble(token);
  SG_CHECK(value.has_value(), path, ":", line, ": column ", column, " ('", token, "') is not a finite number");
  return *value;
}

template <int R, int C>
Eigen::Matrix<double, R, C> ParseMatrix(const std::vector<std::string>& tokens, int first, const std::string& path,
                                        size_t line) {
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R * C; ++i) m(i / C, i % C) = ParseNumber(tokens[first + i], path, line, first + i + 1);
  return m;
}

template <typename Matrix>
void AppendMatrix(std::ostringstream& out, const Matrix& m) {
  for (int r = 0; r < m.rows(); ++r) {
    for (int c = 0; c < m.cols(); ++c) out << ' ' << m(r, c);
  }
}

}  // namespace

std::vector<RelativePosePair> ReadRelativePosePairs(const std::string& path) {
  std::vector<RelativePosePair> pairs;
  ForEachDataLine(path, "relative-pose pair file", [&](const std::string& text, size_t line) {
    std::istringstream in(text);
    std::vector<std::string> tokens;
    for (std::string token; in >> token;) tokens.push_back(token);
    SG_CHECK(tokens.size() == kRelativePosePairColumns, path, ":", line, ": expected ", kRelativePosePairColumns,
             " columns (name0 name1 rot0 rot1 K0[9] K1[9] T_0to1[16]), got ", tokens.size());
    RelativePosePair p;
    p.name0 = tokens[0];
    p.name1 = tokens[1];
    for (int c = 2; c < 4; ++c) {
      SG_CHECK(ParseNumber(tokens[c], path, line, c + 1) == 0, path, ":", line, ": rot", c - 2, " is ", tokens[c],
               "; only 0 is supported (extract features on the images as stored)");
    }
    p.K0 = ParseMatrix<3, 3>(tokens, 4, path, line);
    p.K1 = ParseMatrix<3, 3>(tokens, 13, path, line);
    p.T_0to1 = ParseMatrix<4, 4>(tokens, 22, path, line);
    for (const auto* k : {&p.K0, &p.K1}) {
      SG_CHECK(
          (*k)(0, 0) > 0 && (*k)(1, 1) > 0 && (*k)(2, 2) == 1 && (*k)(1, 0) == 0 && (*k)(2, 0) == 0 && (*k)(2, 1) == 0,
          path, ":", line, ": K", (k == &p.K0 ? 0 : 1),
          " must be upper triangular with positive focal lengths and K[2][2] = 1");
    }
    const Eigen::Matrix3d r = p.T_0to1.topLeftCorner<3, 3>();
    SG_CHECK((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < kRotationTolerance &&
                 std::abs(r.determinant() - 1) < kRotationTolerance &&
                 p.T_0to1.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1)),
             path, ":", line,
             ": T_0to1 is not a rigid transform (rotation part not orthonormal or last row not 0 0 0 1)");
    pairs.push_back(std::move(p));
  });
  return pairs;
}

void WriteRelativePosePairs(const std::string& path, const std::vector<RelativePosePair>& pairs) {
  std::ostringstream out;
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  for (const RelativePosePair& p : pairs) {
    SG_CHECK(p.name0.find_first_of(" \t\n") == std::string::npos && p.name1.find_first_of(" \t\n") == std::string::npos,
             path, ": image names with whitespace cannot be written ('", p.name0, "', '", p.name1, "')");
    out << p.name0 << ' ' << p.name1 << " 0 0";
    AppendMatrix(out, p.K0);
    AppendMatrix(out, p.K1);
    AppendMatrix(out, p.T_0to1);
    out << '\n';
  }
  WriteTextFileAtomically(path, out.str());
}

Eigen::Matrix3d PinholeMatrix(const Camera& camera, const std::string& what) {
  const std::string model = camera.Model().name;
  const std::vector<double>& p = camera.params;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  size_t distortion_begin = 0;
  if (model == "SIMPLE_PINHOLE" || model == "SIMPLE_RADIAL" || model == "RADIAL") {
    fx = fy = p[0];
    cx = p[1];
    cy = p[2];
    distortion_begin = 3;
  } else if (model == "PINHOLE" || model == "OPENCV" || model == "FULL_OPENCV") {
    fx = p[0];
    fy = p[1];
    cx = p[2];
    cy = p[3];
    distortion_begin = 4;
  } else {
    SG_THROW(what, ": camera model ", model, " has no pinhole matrix");
  }
  for (size_t i = distortion_begin; i < p.size(); ++i) {
    SG_CHECK(std::abs(p[i]) < kZeroDistortion, what, ": camera ", camera.camera_id, " (", model,
             ") has non-zero distortion; a relative-pose pair file holds only K (undistort the images first)");
  }
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = fx;
  k(1, 1) = fy;
  k(0, 2) = cx;
  k(1, 2) = cy;
  return k;
}

std::vector<RelativePosePair> MakeRelativePosePairs(const Reconstruction& model, const std::vector<ImagePair>& pairs) {
  std::vector<ImagePair> wanted = pairs;
  if (wanted.empty()) {
    std::vector<std::string> names;
    for (const auto& [id, image] : model.images) names.push_back(image.name);
    std::sort(names.begin(), names.end());
    for (size_t i = 0; i < names.size(); ++i) {
      for (size_t j = i + 1; j < names.size(); ++j) wanted.emplace_back(names[i], names[j]);
    }
  }
  std::vector<RelativePosePair> out;
  for (const auto& [name0, name1] : wanted) {
    const ModelImage* image0 = model.FindImageByName(name0);
    const ModelImage* image1 = model.FindImageByName(name1);
    SG_CHECK(image0 && image1, "pair ", name0, " ", name1, ": image '", (image0 ? name1 : name0),
             "' is not in the ground-truth model");
    RelativePosePair p;
    p.name0 = name0;
    p.name1 = name1;
    p.K0 = PinholeMatrix(model.cameras.at(image0->camera_id), "image " + name0);
    p.K1 = PinholeMatrix(model.cameras.at(image1->camera_id), "image " + name1);
    const Rigid3d cam1_from_cam0 = image1->cam_from_world * image0->cam_from_world.Inverse();
    p.T_0to1.topLeftCorner<3, 3>() = cam1_from_cam0.rotation.toRotationMatrix();
    p.T_0to1.topRightCorner<3, 1>() = cam1_from_cam0.translation;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace sceneglue
