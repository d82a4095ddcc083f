#include "localization/inloc_dataset.h"

#include <matio.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>

#include "util/error.h"
#include "util/input_limits.h"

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

// matio reports some read errors (a compressed variable that ends early)
// only through its logger: collect them for the read in progress.
thread_local std::string* matio_messages = nullptr;

void CollectMatioMessage(int level, char* message) {
  constexpr int kWarningOrWorse = 4;  // matio: 1 error, 2 critical, 4 warning, 8 message, 16 debug
  if (matio_messages && level <= kWarningOrWorse && message) *matio_messages += message;
}

// MAT v5: a 128-byte header, then top-level data elements (an 8-byte tag:
// type and byte count, or a 4-byte "small element" tag). matio zero-fills a
// variable whose data runs past the end of the file, so a truncated file is
// caught here: every element must fit. v7.3 files are HDF5 (checked by HDF5).
void CheckMat5ElementsFit(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  SG_CHECK(file, path, ": cannot open");
  const uint64_t size = static_cast<uint64_t>(file.tellg());
  constexpr uint64_t kHeaderBytes = 128;
  SG_CHECK(size >= kHeaderBytes, path, ": ", size, " bytes is too short for a MAT file (truncated?)");
  unsigned char header[kHeaderBytes];
  file.seekg(0);
  file.read(reinterpret_cast<char*>(header), kHeaderBytes);
  const bool little_endian = header[126] == 'I' && header[127] == 'M';
  SG_CHECK(little_endian || (header[126] == 'M' && header[127] == 'I'), path, ": not a MAT file (no endian indicator)");
  auto u16 = [&](const unsigned char* p) { return little_endian ? p[0] | p[1] << 8 : p[1] | p[0] << 8; };
  auto u32 = [&](const unsigned char* p) {
    return little_endian ? uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24
                         : uint32_t{p[3]} | uint32_t{p[2]} << 8 | uint32_t{p[1]} << 16 | uint32_t{p[0]} << 24;
  };
  constexpr int kVersion73 = 0x0200;
  if (u16(header + 124) == kVersion73) return;
  constexpr uint32_t kCompressed = 15;  // miCOMPRESSED: not padded to 8 bytes
  uint64_t offset = kHeaderBytes;
  while (offset < size) {
    unsigned char tag[8];
    SG_CHECK(size - offset >= 8, path, ": truncated (a partial element tag at byte ", offset, ")");
    file.seekg(static_cast<std::streamoff>(offset));
    file.read(reinterpret_cast<char*>(tag), 8);
    const uint32_t type = u32(tag), bytes = u32(tag + 4);
    uint64_t element = 8;
    if ((type >> 16) == 0) element += type == kCompressed ? bytes : (uint64_t{bytes} + 7) / 8 * 8;
    SG_CHECK(offset + element <= size, path, ": truncated: the element at byte ", offset, " needs ", element,
             " bytes, the file ends after ", size - offset);
    offset += element;
  }
}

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
  static std::once_flag install_logger;
  std::call_once(install_logger, [] { Mat_LogInitFunc("sceneglue", CollectMatioMessage); });
  CheckMat5ElementsFit(mat_path);
  std::string messages;
  matio_messages = &messages;
  MatFile file(Mat_Open(mat_path.c_str(), MAT_ACC_RDONLY));
  // The declared size first: a compressed variable could otherwise declare gigabytes.
  MatVariable info(file.mat ? Mat_VarReadInfo(file.mat, variable.c_str()) : nullptr);
  if (info.var) {
    uint64_t count = 1;
    for (int d = 0; d < info.var->rank; ++d) {
      const uint64_t extent = info.var->dims[d];
      SG_CHECK(extent <= static_cast<uint64_t>(std::numeric_limits<int>::max()) &&
                   (extent == 0 || count <= static_cast<uint64_t>(GetInputLimits().max_dataset_bytes) / 8 / extent),
               mat_path, ": ", variable, " declares more than --max-dataset-bytes (",
               GetInputLimits().max_dataset_bytes, ")");
      count *= extent;
    }
  }
  MatVariable var(info.var ? Mat_VarRead(file.mat, variable.c_str()) : nullptr);
  matio_messages = nullptr;
  SG_CHECK(file.mat, mat_path, ": cannot open as a MAT file");
  SG_CHECK(messages.empty(), mat_path, ": cannot read ", variable, ": ", messages);
  SG_CHECK(var.var, mat_path, ": no variable ", variable);
  SG_CHECK(var.var->rank == 3 && var.var->dims[2] == 3, mat_path, ": ", variable, " must be H x W x 3, rank ",
           var.var->rank);
  SG_CHECK(!var.var->isComplex && (var.var->class_type == MAT_C_DOUBLE || var.var->class_type == MAT_C_SINGLE),
           mat_path, ": ", variable, " must be real double or single");
  const size_t element_bytes = var.var->class_type == MAT_C_DOUBLE ? sizeof(double) : sizeof(float);
  SG_CHECK(var.var->data && var.var->nbytes >= var.var->dims[0] * var.var->dims[1] * 3 * element_bytes, mat_path, ": ",
           variable, " holds fewer values than its shape");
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
  SG_CHECK(var.var && Mat_VarWrite(file.mat, var.var, MAT_COMPRESSION_NONE) == 0, mat_path, ": cannot write ",
           variable);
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
