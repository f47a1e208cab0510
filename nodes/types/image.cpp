#include "nodes/types/image.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mf {

namespace {
Digest volume_digest(std::string_view type, const Grid& grid, const std::vector<float>& data) {
  Hasher h;
  h.str(type);
  grid.hash(h);
  h.u64(data.size());
  h.bytes(data.data(), data.size() * sizeof(float));
  return h.finish();
}
}  // namespace

Digest Image::digest() const { return volume_digest(kTypeName, grid, data); }

void Image::encode(ByteWriter& out) const {
  grid.encode(out);
  out.put_vec(data);
}

std::shared_ptr<const Value> Image::decode(ByteReader& in) {
  auto img = std::make_shared<Image>();
  img->grid = Grid::decode(in);
  img->data = in.get_vec<float>();
  if (static_cast<std::int64_t>(img->data.size()) != img->grid.voxel_count())
    throw std::runtime_error("encoded image has " + std::to_string(img->data.size()) + " values for " +
                             img->grid.describe());
  return img;
}

std::string Image::summary() const {
  std::ostringstream s;
  s << "image " << grid.describe();
  if (!data.empty()) {
    auto [lo, hi] = std::minmax_element(data.begin(), data.end());
    s << ", range [" << *lo << ", " << *hi << "]";
  }
  return s.str();
}

Digest Field::digest() const { return volume_digest(kTypeName, grid, data); }

void Field::encode(ByteWriter& out) const {
  grid.encode(out);
  out.put_vec(data);
}

std::shared_ptr<const Value> Field::decode(ByteReader& in) {
  auto f = std::make_shared<Field>();
  f->grid = Grid::decode(in);
  f->data = in.get_vec<float>();
  if (static_cast<std::int64_t>(f->data.size()) != 3 * f->grid.voxel_count())
    throw std::runtime_error("encoded field has the wrong number of values for " + f->grid.describe());
  return f;
}

std::string Field::summary() const {
  float max_len2 = 0;
  for (std::size_t v = 0; v + 2 < data.size(); v += 3)
    max_len2 = std::max(max_len2, data[v] * data[v] + data[v + 1] * data[v + 1] + data[v + 2] * data[v + 2]);
  std::ostringstream s;
  s << "field " << grid.describe() << ", max |u| " << std::sqrt(max_len2) << " mm";
  return s.str();
}

}  // namespace mf
