// The refinement's bicubic interpolant over a float window addressed in
// whole-image coordinates: Catmull-Rom (cubic Hermite with central-difference
// tangents) along each of four rows, then down the column, indices clamped
// to the window, as ceres::BiCubicInterpolator over a Grid2D<float, 1> — the
// same operations in the same order, so the same doubles — but inline and
// without a bounds test per value where the 4 x 4 support lies inside the
// window (ceres' spline calls were ~40% of `sceneglue refine`'s profile).
// EvaluateMany does n points at once, the four rows' splines side by side in
// AVX registers where the CPU has AVX (no FMA: the same roundings).
#pragma once

#include <algorithm>
#include <cmath>

namespace sceneglue {

class BicubicInterpolant {
 public:
  BicubicInterpolant() = default;
  // data: rows x cols floats, row-major; (row0, col0) is its top-left sample.
  BicubicInterpolant(const float* data, int row0, int col0, int rows, int cols)
      : data_(data), row0_(row0), col0_(col0), rows_(rows), cols_(cols) {}

  // f[k], dfdr[k], dfdc[k] at (r[k], c[k]) for k < n; equal to Evaluate's.
  void EvaluateMany(const double* r, const double* c, int n, double* f, double* dfdr, double* dfdc) const;

  // f at (r, c) (rows, columns), and its derivatives (dfdr / dfdc may be null).
  void Evaluate(double r, double c, double* f, double* dfdr, double* dfdc) const {
    const int row = static_cast<int>(std::floor(r));
    const int col = static_cast<int>(std::floor(c));
    const double x = c - col, y = r - row;
    double fr[4], dr[4];  // per row: the value and the column derivative at c
    float tile[16];
    long stride = 0;
    const float* p = Support(row - 1, col - 1, tile, &stride);
    for (int k = 0; k < 4; ++k, p += stride) Spline(p[0], p[1], p[2], p[3], x, &fr[k], &dr[k]);
    double value, derivative_r;
    Spline(fr[0], fr[1], fr[2], fr[3], y, &value, &derivative_r);
    if (f != nullptr) *f = value;
    if (dfdr != nullptr) *dfdr = derivative_r;
    if (dfdc != nullptr) {
      double derivative_c, unused;
      Spline(dr[0], dr[1], dr[2], dr[3], y, &derivative_c, &unused);
      *dfdc = derivative_c;
    }
  }

  // The 4 x 4 support that starts at (row, col) (the sample above and left
  // of a point's cell): its first value in the window, rows *stride apart,
  // where it lies inside; elsewhere `tile` filled with the clamped values
  // (stride 4), as ceres' Grid2D clamps.
  const float* Support(int row, int col, float tile[16], long* stride) const {
    const int i = row - row0_, j = col - col0_;
    if (i >= 0 && j >= 0 && i + 3 < rows_ && j + 3 < cols_) {
      *stride = cols_;
      return data_ + static_cast<long>(i) * cols_ + j;
    }
    for (int k = 0; k < 4; ++k) {
      const int r = std::min(std::max(0, i + k), rows_ - 1);
      for (int m = 0; m < 4; ++m)
        tile[4 * k + m] = data_[static_cast<long>(r) * cols_ + std::min(std::max(0, j + m), cols_ - 1)];
    }
    *stride = 4;
    return tile;
  }

 private:
  // The cubic through p1 (x = 0) and p2 (x = 1) with tangents (p2 - p0) / 2
  // and (p3 - p1) / 2, and its derivative, in ceres' order of operations.
  static void Spline(double p0, double p1, double p2, double p3, double x, double* f, double* dfdx) {
    const double a = 0.5 * (-p0 + 3.0 * p1 - 3.0 * p2 + p3);
    const double b = 0.5 * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3);
    const double c = 0.5 * (-p0 + p2);
    const double d = p1;
    *f = d + x * (c + x * (b + x * a));
    *dfdx = c + x * (2.0 * b + 3.0 * a * x);
  }

  const float* data_ = nullptr;
  int row0_ = 0, col0_ = 0, rows_ = 0, cols_ = 0;
};

}  // namespace sceneglue
