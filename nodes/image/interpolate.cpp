#include "nodes/image/interpolate.h"

#include <algorithm>
#include <cmath>

#include "framework/context.h"
#include "framework/error.h"

namespace mf {

Interpolation interpolation_from_name(const std::string& name) {
  if (name == "linear") return Interpolation::Linear;
  if (name == "cubic") return Interpolation::Cubic;
  throw Error("unknown interpolation '" + name + "'", "use linear or cubic");
}

namespace {

// Mirror an index into [0, n): ... 2 1 | 0 1 2 ... n-1 | n-2 ... (whole-sample symmetry).
inline std::int64_t mirror(std::int64_t i, std::int64_t n) {
  if (n == 1) return 0;
  const std::int64_t period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

// The causal and anticausal recursions of the cubic B-spline prefilter (Unser, Aldroubi & Eden 1993;
// mirror-boundary initial values as in Thevenaz, Blu & Unser 2000) on W lines of n samples at once,
// interleaved (sample i of line l at c[i * W + l]): the lines of the strided axes are filtered W
// neighbours together, so each step reads whole cache lines and the lane loop vectorises. Every line
// sees the same operations in the same order as alone.
template <int W>
void prefilter_lines(double* c, std::int64_t n) {
  if (n < 2) return;
  const double z = std::sqrt(3.0) - 2.0;
  const double gain = (1 - z) * (1 - 1 / z);
  for (std::int64_t i = 0; i < n * W; ++i) c[i] *= gain;
  // Initial causal value: the mirror-extended sum, truncated where z^k is below float precision.
  const auto horizon = static_cast<std::int64_t>(std::ceil(std::log(1e-9) / std::log(std::abs(z))));
  double sum[W];
  for (int l = 0; l < W; ++l) sum[l] = c[l];
  if (horizon < n) {
    double zn = z;
    for (std::int64_t k = 1; k < horizon; ++k, zn *= z)
      for (int l = 0; l < W; ++l) sum[l] += zn * c[k * W + l];
  } else {
    double zn = z, z2n = std::pow(z, static_cast<double>(n - 1));
    const double iz = 1 / z;
    for (int l = 0; l < W; ++l) sum[l] = c[l] + z2n * c[(n - 1) * W + l];
    z2n *= z2n * iz;
    for (std::int64_t k = 1; k < n - 1; ++k) {
      for (int l = 0; l < W; ++l) sum[l] += (zn + z2n) * c[k * W + l];
      zn *= z;
      z2n *= iz;
    }
    for (int l = 0; l < W; ++l) sum[l] /= 1 - zn * zn;
  }
  for (int l = 0; l < W; ++l) c[l] = sum[l];
  for (std::int64_t i = 1; i < n; ++i)
    for (int l = 0; l < W; ++l) c[i * W + l] += z * c[(i - 1) * W + l];
  for (int l = 0; l < W; ++l) c[(n - 1) * W + l] = (z / (z * z - 1)) * (z * c[(n - 2) * W + l] + c[(n - 1) * W + l]);
  for (std::int64_t i = n - 2; i >= 0; --i)
    for (int l = 0; l < W; ++l) c[i * W + l] = z * (c[(i + 1) * W + l] - c[i * W + l]);
}

}  // namespace

void bspline_prefilter(std::vector<float>& data, const std::array<std::int64_t, 3>& dims) {
  const std::int64_t strides[3] = {1, dims[0], dims[0] * dims[1]};
  for (int axis = 0; axis < 3; ++axis) {
    const std::int64_t n = dims[axis];
    if (n < 2) continue;
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;  // the two other axes
    const std::int64_t lines = dims[a1] * dims[a2];
    if (axis == 0) {  // contiguous lines, one at a time
      parallel_for(0, lines, 64, [&](std::int64_t lo, std::int64_t hi) {
        std::vector<double> line(static_cast<std::size_t>(n));
        for (std::int64_t l = lo; l < hi; ++l) {
          float* p = &data[static_cast<std::size_t>(l * n)];
          for (std::int64_t i = 0; i < n; ++i) line[i] = p[i];
          prefilter_lines<1>(line.data(), n);
          for (std::int64_t i = 0; i < n; ++i) p[i] = static_cast<float>(line[i]);
        }
      });
      continue;
    }
    // Strided axes: blocks of kLanes neighbouring x positions (the last block of a row may be narrower,
    // then its missing lanes are filtered as copies of the last one and not written back).
    constexpr int kLanes = 16;
    const std::int64_t blocks_per_row = (dims[0] + kLanes - 1) / kLanes, rows = lines / dims[0];
    parallel_for(0, blocks_per_row * rows, 4, [&](std::int64_t lo, std::int64_t hi) {
      std::vector<double> buf(static_cast<std::size_t>(n * kLanes));
      for (std::int64_t b = lo; b < hi; ++b) {
        const std::int64_t x0 = (b % blocks_per_row) * kLanes, other = b / blocks_per_row;
        const int width = static_cast<int>(std::min<std::int64_t>(kLanes, dims[0] - x0));
        const std::int64_t start = x0 + other * strides[a2];
        for (std::int64_t i = 0; i < n; ++i) {
          const float* p = &data[static_cast<std::size_t>(start + i * strides[axis])];
          for (int l = 0; l < kLanes; ++l) buf[i * kLanes + l] = p[std::min(l, width - 1)];
        }
        prefilter_lines<kLanes>(buf.data(), n);
        for (std::int64_t i = 0; i < n; ++i) {
          float* p = &data[static_cast<std::size_t>(start + i * strides[axis])];
          for (int l = 0; l < width; ++l) p[l] = static_cast<float>(buf[i * kLanes + l]);
        }
      }
    });
  }
}

ImageSampler::ImageSampler(const Image& image, Interpolation mode) : image_(image), mode_(mode), map_(image.grid) {
  if (mode_ == Interpolation::Cubic) {
    coefficients_ = image.data;
    bspline_prefilter(coefficients_, image.grid.dims);
  }
}

float ImageSampler::at_index(const std::array<double, 3>& ijk_in, float outside) const {
  std::array<double, 3> ijk = ijk_in;
  const auto& d = image_.grid.dims;
  for (int a = 0; a < 3; ++a) {
    const double hi = static_cast<double>(d[a] - 1);
    if (!(ijk[a] >= -0.5 && ijk[a] <= hi + 0.5)) return outside;  // also catches NaN
    ijk[a] = std::clamp(ijk[a], 0.0, hi);
  }
  return mode_ == Interpolation::Linear ? linear(ijk) : cubic(ijk);
}

float ImageSampler::linear(const std::array<double, 3>& ijk) const {
  const auto& d = image_.grid.dims;
  std::int64_t b[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    b[a] = std::min<std::int64_t>(static_cast<std::int64_t>(ijk[a]), std::max<std::int64_t>(d[a] - 2, 0));
    f[a] = ijk[a] - static_cast<double>(b[a]);
  }
  const std::int64_t sx = d[0] > 1 ? 1 : 0, sy = d[1] > 1 ? d[0] : 0, sz = d[2] > 1 ? d[0] * d[1] : 0;
  const float* p = &image_.data[static_cast<std::size_t>(b[0] + d[0] * (b[1] + d[1] * b[2]))];
  const double c00 = p[0] + f[0] * (p[sx] - p[0]), c10 = p[sy] + f[0] * (p[sy + sx] - p[sy]);
  const double c01 = p[sz] + f[0] * (p[sz + sx] - p[sz]), c11 = p[sz + sy] + f[0] * (p[sz + sy + sx] - p[sz + sy]);
  const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
  return static_cast<float>(c0 + f[2] * (c1 - c0));
}

bool ImageSampler::linear_with_gradient(const std::array<double, 3>& x, float& value, std::array<double, 3>& gradient) const {
  std::array<double, 3> ijk = map_(x);
  const auto& d = image_.grid.dims;
  std::int64_t b[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    const double hi = static_cast<double>(d[a] - 1);
    if (!(ijk[a] >= -0.5 && ijk[a] <= hi + 0.5)) return false;
    ijk[a] = std::clamp(ijk[a], 0.0, hi);
    b[a] = std::min<std::int64_t>(static_cast<std::int64_t>(ijk[a]), std::max<std::int64_t>(d[a] - 2, 0));
    f[a] = ijk[a] - static_cast<double>(b[a]);
  }
  const std::int64_t sx = d[0] > 1 ? 1 : 0, sy = d[1] > 1 ? d[0] : 0, sz = d[2] > 1 ? d[0] * d[1] : 0;
  const float* p = &image_.data[static_cast<std::size_t>(b[0] + d[0] * (b[1] + d[1] * b[2]))];
  const double v000 = p[0], v100 = p[sx], v010 = p[sy], v110 = p[sy + sx];
  const double v001 = p[sz], v101 = p[sz + sx], v011 = p[sz + sy], v111 = p[sz + sy + sx];
  const double c00 = v000 + f[0] * (v100 - v000), c10 = v010 + f[0] * (v110 - v010);
  const double c01 = v001 + f[0] * (v101 - v001), c11 = v011 + f[0] * (v111 - v011);
  const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
  value = static_cast<float>(c0 + f[2] * (c1 - c0));
  // Derivatives along the three index axes (zero along an axis of one voxel: sx/sy/sz = 0 there).
  const double dx0 = (v100 - v000) + f[1] * ((v110 - v010) - (v100 - v000));
  const double dx1 = (v101 - v001) + f[1] * ((v111 - v011) - (v101 - v001));
  const double di = dx0 + f[2] * (dx1 - dx0);
  const double dj = (c10 - c00) + f[2] * ((c11 - c01) - (c10 - c00));
  const double dk = c1 - c0;
  // World gradient = (d index / d world)^T (d value / d index).
  const auto& m = map_.inverse;
  for (int c = 0; c < 3; ++c) gradient[c] = m[c] * di + m[3 + c] * dj + m[6 + c] * dk;
  return true;
}

bool ImageSampler::value_and_gradient(const std::array<double, 3>& x, float& value, std::array<double, 3>& gradient) const {
  if (mode_ == Interpolation::Linear) return linear_with_gradient(x, value, gradient);
  std::array<double, 3> ijk = map_(x);
  const auto& d = image_.grid.dims;
  std::int64_t idx[3][4];
  std::array<double, 4> w[3], dw[3];
  int taps[3];
  for (int a = 0; a < 3; ++a) {
    const double hi = static_cast<double>(d[a] - 1);
    if (!(ijk[a] >= -0.5 && ijk[a] <= hi + 0.5)) return false;
    ijk[a] = std::clamp(ijk[a], 0.0, hi);
    if (d[a] == 1) {
      taps[a] = 1, idx[a][0] = 0, w[a] = {1, 0, 0, 0}, dw[a] = {0, 0, 0, 0};
      continue;
    }
    taps[a] = 4;
    const double fl = std::floor(ijk[a]);
    w[a] = bspline_weights(ijk[a] - fl);
    dw[a] = bspline_derivative_weights(ijk[a] - fl);
    for (int m = 0; m < 4; ++m) idx[a][m] = mirror(static_cast<std::int64_t>(fl) - 1 + m, d[a]);
  }
  double v = 0, di = 0, dj = 0, dk = 0;
  for (int k = 0; k < taps[2]; ++k)
    for (int j = 0; j < taps[1]; ++j) {
      const float* row = &coefficients_[static_cast<std::size_t>(d[0] * (idx[1][j] + d[1] * idx[2][k]))];
      double r = 0, rd = 0;
      for (int i = 0; i < taps[0]; ++i) r += w[0][i] * row[idx[0][i]], rd += dw[0][i] * row[idx[0][i]];
      v += w[1][j] * w[2][k] * r;
      di += w[1][j] * w[2][k] * rd;
      dj += dw[1][j] * w[2][k] * r;
      dk += w[1][j] * dw[2][k] * r;
    }
  value = static_cast<float>(v);
  const auto& m = map_.inverse;
  for (int c = 0; c < 3; ++c) gradient[c] = m[c] * di + m[3 + c] * dj + m[6 + c] * dk;
  return true;
}

float ImageSampler::cubic(const std::array<double, 3>& ijk) const {
  const auto& d = image_.grid.dims;
  std::int64_t idx[3][4];
  std::array<double, 4> w[3];
  int taps[3];
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 1) {
      taps[a] = 1;
      idx[a][0] = 0;
      w[a] = {1, 0, 0, 0};
      continue;
    }
    taps[a] = 4;
    const double fl = std::floor(ijk[a]);
    w[a] = bspline_weights(ijk[a] - fl);
    for (int m = 0; m < 4; ++m) idx[a][m] = mirror(static_cast<std::int64_t>(fl) - 1 + m, d[a]);
  }
  double v = 0;
  for (int k = 0; k < taps[2]; ++k)
    for (int j = 0; j < taps[1]; ++j) {
      const float* row = &coefficients_[static_cast<std::size_t>(d[0] * (idx[1][j] + d[1] * idx[2][k]))];
      double r = 0;
      for (int i = 0; i < taps[0]; ++i) r += w[0][i] * row[idx[0][i]];
      v += w[1][j] * w[2][k] * r;
    }
  return static_cast<float>(v);
}

namespace {

// moving(P(x) + u(x)) at every voxel x of `target`: P affine (nullptr: the identity), u interleaved on
// that grid (nullptr: zero).
Image warp_offsets(const Image& moving, const Grid& target, const std::array<double, 16>* affine, const float* u,
                   Interpolation mode, float outside) {
  Image out(target);
  const ImageSampler sampler(moving, mode);
  const RowIndexMap rows(target, sampler.index_map(), affine);
  const auto& md = moving.grid.dims;
  const std::int64_t nx = target.dims[0], ny = target.dims[1], sy = md[0], sz = md[0] * md[1];
  const float zero[3] = {0, 0, 0};
  parallel_for(0, target.dims[1] * target.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const auto row_base = rows.base(row % ny, row / ny);
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::size_t v = static_cast<std::size_t>(i + nx * row);
        const auto t = rows.at(row_base, i, u ? &u[3 * v] : zero);
        std::int64_t b[3];
        double f[3];
        if (mode != Interpolation::Linear || !interior_cell(t, md, b, f)) {  // the sampler's own rules
          out.data[v] = sampler.at_index(t, outside);
          continue;
        }
        // ImageSampler::linear's sums, inline: most of a warp's voxels take this path.
        const float* p = &moving.data[static_cast<std::size_t>(b[0] + sy * b[1] + sz * b[2])];
        const double c00 = p[0] + f[0] * (p[1] - p[0]), c10 = p[sy] + f[0] * (p[sy + 1] - p[sy]);
        const double c01 = p[sz] + f[0] * (p[sz + 1] - p[sz]), c11 = p[sz + sy] + f[0] * (p[sz + sy + 1] - p[sz + sy]);
        const double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
        out.data[v] = static_cast<float>(c0 + f[2] * (c1 - c0));
      }
    }
  });
  return out;
}

}  // namespace

Image warp_by_field(const Image& moving, const Field& u, Interpolation mode, float outside) {
  return warp_offsets(moving, u.grid, nullptr, u.data.data(), mode, outside);
}

Image warp_image(const Image& moving, const Grid& target, const Transform& t, Interpolation mode, float outside) {
  // The identity (a resampling), one affine, and a dense field on the target grid itself
  // (transform.from_field's): the moving index is then affine along each row, and the field's value at
  // each voxel is read directly rather than interpolated at a point on that voxel anyway.
  if (t.elements.empty()) return warp_offsets(moving, target, nullptr, nullptr, mode, outside);
  const TransformElement& only = t.elements[0];
  if (t.elements.size() == 1 && only.kind == TransformElement::Kind::Affine)
    return warp_offsets(moving, target, &only.matrix, nullptr, mode, outside);
  if (t.elements.size() == 1 && only.kind == TransformElement::Kind::Displacement && only.field->grid.same_geometry(target))
    return warp_offsets(moving, target, nullptr, only.field->data.data(), mode, outside);
  Image out(target);
  const ImageSampler sampler(moving, mode);
  const TransformSampler chain(t);
  const std::int64_t nx = target.dims[0], ny = target.dims[1];
  parallel_for(0, target.dims[1] * target.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      float* dst = &out.data[static_cast<std::size_t>(nx * row)];
      for (std::int64_t i = 0; i < nx; ++i) dst[i] = sampler.at_world(chain.apply(target.to_world({static_cast<double>(i), j, k})), outside);
    }
  });
  return out;
}

}  // namespace mf
