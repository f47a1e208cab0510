#include "nodes/types/transform.h"

#include <cmath>
#include <sstream>

namespace mf {

std::shared_ptr<Transform> Transform::affine(const std::array<double, 16>& matrix) {
  auto t = std::make_shared<Transform>();
  TransformElement e;
  e.matrix = matrix;
  t->elements.push_back(e);
  return t;
}

std::array<double, 3> sample_displacement(const Field& field, const std::array<double, 3>& x) {
  const auto& g = field.grid;
  auto ijk = g.to_index(x);
  std::array<std::int64_t, 3> base;
  std::array<double, 3> frac;
  for (int a = 0; a < 3; ++a) {
    double f = std::floor(ijk[a]);
    base[a] = static_cast<std::int64_t>(f);
    frac[a] = ijk[a] - f;
    if (g.dims[a] == 1) {  // a flat axis: only its single slice exists
      if (std::abs(ijk[a]) > 0.5) return {0, 0, 0};
      base[a] = 0;
      frac[a] = 0;
    }
  }
  std::array<double, 3> u{0, 0, 0};
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1;
    std::array<std::int64_t, 3> c;
    for (int a = 0; a < 3; ++a) {
      int bit = (corner >> a) & 1;
      c[a] = base[a] + bit;
      w *= bit ? frac[a] : 1 - frac[a];
    }
    if (w == 0) continue;
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && c[a] >= 0 && c[a] < g.dims[a];
    if (!inside) continue;
    const float* v = &field.data[3 * g.index(c[0], c[1], c[2])];
    for (int a = 0; a < 3; ++a) u[a] += w * v[a];
  }
  return u;
}

std::array<double, 3> Transform::apply(const std::array<double, 3>& x) const {
  std::array<double, 3> p = x;
  for (const auto& e : elements) {
    if (e.kind == TransformElement::Kind::Affine) {
      const auto& m = e.matrix;
      p = {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3], m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
           m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
    } else {
      auto u = sample_displacement(*e.field, p);
      p = {p[0] + u[0], p[1] + u[1], p[2] + u[2]};
    }
  }
  return p;
}

Digest Transform::digest() const {
  Hasher h;
  h.str(kTypeName).u64(elements.size());
  for (const auto& e : elements) {
    h.u64(static_cast<std::uint64_t>(e.kind));
    if (e.kind == TransformElement::Kind::Affine)
      for (double v : e.matrix) h.f64(v);
    else
      h.digest(e.field->digest());
  }
  return h.finish();
}

void Transform::encode(ByteWriter& w) const {
  w.put<std::uint64_t>(elements.size());
  for (const auto& e : elements) {
    w.put(e.kind);
    if (e.kind == TransformElement::Kind::Affine) w.put(e.matrix);
    else e.field->encode(w);
  }
}

std::shared_ptr<const Value> Transform::decode(ByteReader& r) {
  auto t = std::make_shared<Transform>();
  auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    TransformElement e;
    e.kind = r.get<TransformElement::Kind>();
    if (e.kind == TransformElement::Kind::Affine) e.matrix = r.get<decltype(e.matrix)>();
    else e.field = std::static_pointer_cast<const Field>(Field::decode(r));
    t->elements.push_back(std::move(e));
  }
  return t;
}

std::string Transform::summary() const {
  std::ostringstream s;
  s << "transform of " << elements.size() << " element" << (elements.size() == 1 ? "" : "s");
  for (const auto& e : elements) s << (e.kind == TransformElement::Kind::Affine ? " [affine]" : " [field]");
  return s.str();
}

}  // namespace mf
