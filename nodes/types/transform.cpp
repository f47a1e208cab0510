#include "nodes/types/transform.h"

#include <cmath>
#include <sstream>

#include "framework/context.h"
#include "framework/error.h"

namespace mf {

TransformElement TransformElement::affine(const std::array<double, 16>& matrix) {
  TransformElement e;
  e.matrix = matrix;
  return e;
}

TransformElement TransformElement::displacement(std::shared_ptr<const Field> field) {
  TransformElement e;
  e.kind = Kind::Displacement;
  e.field = std::move(field);
  return e;
}

TransformElement TransformElement::ffd(std::shared_ptr<const BSplineField> bspline) {
  TransformElement e;
  e.kind = Kind::BSpline;
  e.bspline = std::move(bspline);
  return e;
}

std::shared_ptr<Transform> Transform::affine(const std::array<double, 16>& matrix) {
  auto t = std::make_shared<Transform>();
  t->elements.push_back(TransformElement::affine(matrix));
  return t;
}

std::shared_ptr<Transform> Transform::prepend(TransformElement e) const {
  auto t = std::make_shared<Transform>();
  t->domain = domain;
  t->elements.reserve(elements.size() + 1);
  t->elements.push_back(std::move(e));
  t->elements.insert(t->elements.end(), elements.begin(), elements.end());
  return t;
}

std::shared_ptr<Transform> Transform::append(TransformElement e) const {
  auto t = std::make_shared<Transform>(*this);
  t->elements.push_back(std::move(e));
  return t;
}

namespace {

// Trilinear displacement of a field at x and, when `gradient` is given, its exact derivative du_r/dx_c
// inside the cell (zero outside the grid, as sample_displacement).
std::array<double, 3> sample_field(const Field& field, const IndexMap& map, const std::array<double, 3>& x,
                                   std::array<double, 9>* gradient) {
  const auto& g = field.grid;
  const auto ijk = map(x);
  std::array<std::int64_t, 3> base;
  std::array<double, 3> frac;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(ijk[a]);
    base[a] = static_cast<std::int64_t>(f);
    frac[a] = ijk[a] - f;
    // On the last slice itself, the cell inside: the same value, and the gradient the field has there
    // rather than the fade to zero beyond it (a field read at its own faces does not fold).
    if (g.dims[a] > 1 && base[a] == g.dims[a] - 1 && frac[a] < 1e-6) base[a] -= 1, frac[a] += 1;
    if (g.dims[a] == 1) {  // a flat axis: only its single slice exists
      if (std::abs(ijk[a]) > 0.5) {
        if (gradient) gradient->fill(0);
        return {0, 0, 0};
      }
      base[a] = 0;
      frac[a] = 0;
    }
  }
  std::array<double, 3> u{0, 0, 0};
  double du_dt[3][3] = {};
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1;
    double dw[3] = {1, 1, 1};  // d w / d t_a
    std::array<std::int64_t, 3> c;
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      const int bit = (corner >> a) & 1;
      c[a] = base[a] + bit;
      inside = inside && c[a] >= 0 && c[a] < g.dims[a];
      const double wa = bit ? frac[a] : 1 - frac[a];
      const double da = g.dims[a] == 1 ? 0.0 : (bit ? 1.0 : -1.0);
      for (int b = 0; b < 3; ++b) dw[b] *= (a == b) ? da : wa;
      w *= wa;
    }
    if (!inside) continue;
    const float* v = &field.data[3 * static_cast<std::size_t>(g.index(c[0], c[1], c[2]))];
    for (int r = 0; r < 3; ++r) {
      u[r] += w * v[r];
      for (int a = 0; a < 3; ++a) du_dt[r][a] += dw[a] * v[r];
    }
  }
  if (gradient)
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) {
        double s = 0;
        for (int a = 0; a < 3; ++a) s += du_dt[r][a] * map.inverse[3 * a + col];
        (*gradient)[3 * r + col] = s;
      }
  return u;
}

// sample_field without the gradient, with a fast path inside the grid (the warps and the working-field
// composition call it once per voxel); the same sums in the same order, so the same bits.
std::array<double, 3> field_value(const Field& field, const IndexMap& map, const std::array<double, 3>& x) {
  const auto& d = field.grid.dims;
  const auto t = map(x);
  std::int64_t b[3];
  double w0[3], w1[3];  // per axis: the weights of the lower and the upper corner
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 1 || !(t[a] >= 0 && t[a] < static_cast<double>(d[a] - 1))) return sample_field(field, map, x, nullptr);
    const double f = std::floor(t[a]);
    b[a] = static_cast<std::int64_t>(f);
    w1[a] = t[a] - f;
    w0[a] = 1 - w1[a];
  }
  const std::size_t step[3] = {3, 3 * static_cast<std::size_t>(d[0]), 3 * static_cast<std::size_t>(d[0] * d[1])};
  const float* p = &field.data[3 * static_cast<std::size_t>(b[0] + d[0] * (b[1] + d[1] * b[2]))];
  std::array<double, 3> u{0, 0, 0};
  for (int corner = 0; corner < 8; ++corner) {
    const int i = corner & 1, j = (corner >> 1) & 1, k = corner >> 2;
    const double w = (i ? w1[0] : w0[0]) * (j ? w1[1] : w0[1]) * (k ? w1[2] : w0[2]);
    const float* v = p + i * step[0] + j * step[1] + k * step[2];
    for (int r = 0; r < 3; ++r) u[r] += w * v[r];
  }
  return u;
}

}  // namespace

TransformSampler::TransformSampler(const Transform& t) : elements_(t.elements) {
  maps_.reserve(elements_.size());
  for (const auto& e : elements_) {
    if (e.kind == TransformElement::Kind::Displacement) maps_.emplace_back(e.field->grid);
    else if (e.kind == TransformElement::Kind::BSpline) maps_.emplace_back(e.bspline->lattice);
    else maps_.emplace_back(Grid{});
  }
}

std::array<double, 3> TransformSampler::apply(std::array<double, 3> p) const {
  for (std::size_t i = 0; i < elements_.size(); ++i) p = step(i, p, nullptr);
  return p;
}

void TransformSampler::apply_each(std::array<double, 3>* points, std::size_t n) const {
  for (std::size_t i = 0; i < elements_.size(); ++i)
    for (std::size_t k = 0; k < n; ++k) points[k] = step(i, points[k], nullptr);
}

std::array<double, 3> TransformSampler::apply_with_jacobian(std::array<double, 3> p, std::array<double, 9>& jac) const {
  jac = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 9> local, next;
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    p = step(i, p, &local);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        next[3 * r + c] = local[3 * r] * jac[c] + local[3 * r + 1] * jac[3 + c] + local[3 * r + 2] * jac[6 + c];
    jac = next;
  }
  return p;
}

// One element applied to p; `jac` (if given) receives the element's own Jacobian at p.
std::array<double, 3> TransformSampler::step(std::size_t i, const std::array<double, 3>& p, std::array<double, 9>* jac) const {
  const auto& e = elements_[i];
  if (e.kind == TransformElement::Kind::Affine) {
    const auto& m = e.matrix;
    if (jac) *jac = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
    return affine_point(m, p);
  }
  std::array<double, 3> u;
  if (e.kind == TransformElement::Kind::Displacement) {
    u = jac ? sample_field(*e.field, maps_[i], p, jac) : field_value(*e.field, maps_[i], p);
  } else if (jac) {
    u = e.bspline->displacement_and_gradient(maps_[i], p, *jac);
  } else {
    u = e.bspline->displacement(maps_[i], p);
  }
  if (jac) (*jac)[0] += 1, (*jac)[4] += 1, (*jac)[8] += 1;
  return {p[0] + u[0], p[1] + u[1], p[2] + u[2]};
}

std::array<double, 3> sample_displacement(const Field& field, const std::array<double, 3>& x) {
  return field_value(field, IndexMap(field.grid), x);
}

std::array<double, 3> sample_displacement(const Field& field, const IndexMap& map, const std::array<double, 3>& x) {
  return field_value(field, map, x);
}

std::array<double, 3> Transform::apply(const std::array<double, 3>& x) const { return TransformSampler(*this).apply(x); }

std::array<double, 3> Transform::apply_with_jacobian(const std::array<double, 3>& x, std::array<double, 9>& jacobian) const {
  return TransformSampler(*this).apply_with_jacobian(x, jacobian);
}

void Transform::apply_batch(std::vector<std::array<double, 3>>& points) const {
  const TransformSampler chain(*this);
  parallel_for(0, static_cast<std::int64_t>(points.size()), 1024, [&](std::int64_t lo, std::int64_t hi) {
    for (std::int64_t i = lo; i < hi; ++i) points[i] = chain.apply(points[i]);
  });
}

std::shared_ptr<Field> Transform::to_field(const Grid& grid) const {
  auto field = std::make_shared<Field>(grid);
  const TransformSampler chain(*this);
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1];
  parallel_for(0, grid.dims[1] * grid.dims[2], 4, [&](std::int64_t lo, std::int64_t hi) {
    std::vector<std::array<double, 3>> x(static_cast<std::size_t>(nx)), y;
    for (std::int64_t row = lo; row < hi; ++row) {
      const double j = static_cast<double>(row % ny), k = static_cast<double>(row / ny);
      for (std::int64_t i = 0; i < nx; ++i) x[i] = grid.to_world({static_cast<double>(i), j, k});
      y = x;
      chain.apply_each(y.data(), y.size());
      for (std::int64_t i = 0; i < nx; ++i) {
        float* u = &field->data[3 * static_cast<std::size_t>(i + nx * row)];
        for (int a = 0; a < 3; ++a) u[a] = static_cast<float>(y[i][a] - x[i][a]);
      }
    }
  });
  return field;
}

Digest Transform::digest() const {
  Hasher h;
  h.str(kTypeName).u64(elements.size());
  for (const auto& e : elements) {
    h.u64(static_cast<std::uint64_t>(e.kind));
    switch (e.kind) {
      case TransformElement::Kind::Affine:
        for (double v : e.matrix) h.f64(v);
        break;
      case TransformElement::Kind::Displacement: h.digest(e.field->digest()); break;
      case TransformElement::Kind::BSpline:
        e.bspline->lattice.hash(h);
        h.bytes(e.bspline->coefficients.data(), e.bspline->coefficients.size() * sizeof(double));
        break;
    }
  }
  h.u64(domain ? 1 : 0);
  if (domain) domain->hash(h);
  return h.finish();
}

void Transform::encode(ByteWriter& w) const {
  w.put<std::uint64_t>(elements.size());
  for (const auto& e : elements) {
    w.put(e.kind);
    switch (e.kind) {
      case TransformElement::Kind::Affine: w.put(e.matrix); break;
      case TransformElement::Kind::Displacement: e.field->encode(w); break;
      case TransformElement::Kind::BSpline:
        e.bspline->lattice.encode(w);
        w.put_vec(e.bspline->coefficients);
        break;
    }
  }
  w.put<std::uint8_t>(domain ? 1 : 0);
  if (domain) domain->encode(w);
}

std::shared_ptr<const Value> Transform::decode(ByteReader& r) {
  auto t = std::make_shared<Transform>();
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    TransformElement e;
    const auto kind = r.get<std::uint8_t>();
    if (kind > static_cast<std::uint8_t>(TransformElement::Kind::BSpline))
      throw Error("encoded transform element " + std::to_string(i) + " has unknown kind " + std::to_string(kind),
                  "the value was written by a newer morphflow or is damaged; recompute it");
    e.kind = static_cast<TransformElement::Kind>(kind);
    if (e.kind == TransformElement::Kind::Affine) {
      e.matrix = r.get<decltype(e.matrix)>();
    } else if (e.kind == TransformElement::Kind::Displacement) {
      e.field = std::static_pointer_cast<const Field>(Field::decode(r));
    } else {
      auto b = std::make_shared<BSplineField>();
      b->lattice = Grid::decode(r);
      b->coefficients = r.get_vec<double>();
      if (b->coefficients.size() != 3 * static_cast<std::size_t>(b->lattice.voxel_count()))
        throw Error("encoded B-spline element " + std::to_string(i) + " has " + std::to_string(b->coefficients.size()) +
                        " coefficients for a " + b->lattice.describe() + " lattice",
                    "the value is damaged; recompute it");
      e.bspline = std::move(b);
    }
    t->elements.push_back(std::move(e));
  }
  if (r.get<std::uint8_t>() == 1) t->domain = Grid::decode(r);
  return t;
}

std::string Transform::summary() const {
  std::ostringstream s;
  s << "transform of " << elements.size() << " element" << (elements.size() == 1 ? "" : "s");
  for (const auto& e : elements) {
    if (e.kind == TransformElement::Kind::Affine) s << " [affine]";
    else if (e.kind == TransformElement::Kind::Displacement) s << " [field]";
    else s << " [ffd " << e.bspline->lattice.describe() << "]";
  }
  return s.str();
}

}  // namespace mf
