#include "nodes/types/image.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "framework/context.h"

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

namespace {

// Reduces data[0, n) chunk by chunk in parallel: `chunk(lo, hi)` gives a chunk's result, `merge` folds
// two. Summaries run after every node on the scheduler's path: a serial pass over a head-sized field
// cost a tenth of a second.
template <class T, class Chunk, class Merge>
T reduce_chunks(std::size_t n, T init, Chunk chunk, Merge merge) {
  std::mutex m;
  T result = init;
  parallel_for(0, static_cast<std::int64_t>(n), 1 << 20, [&](std::int64_t lo, std::int64_t hi) {
    const T part = chunk(static_cast<std::size_t>(lo), static_cast<std::size_t>(hi));
    std::lock_guard<std::mutex> lock(m);
    result = merge(result, part);
  });
  return result;
}

}  // namespace

std::string Image::summary() const {
  std::ostringstream s;
  s << "image " << grid.describe();
  if (!data.empty()) {
    using Range = std::pair<float, float>;
    const Range r = reduce_chunks(
        data.size(), Range{data[0], data[0]},
        [&](std::size_t lo, std::size_t hi) {
          Range c{data[lo], data[lo]};
          for (std::size_t v = lo; v < hi; ++v) c.first = std::min(c.first, data[v]), c.second = std::max(c.second, data[v]);
          return c;
        },
        [](Range a, Range b) { return Range{std::min(a.first, b.first), std::max(a.second, b.second)}; });
    s << ", range [" << r.first << ", " << r.second << "]";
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
  const float max_len2 = reduce_chunks(
      data.size() / 3, 0.0f,
      [&](std::size_t lo, std::size_t hi) {
        float m = 0;
        for (std::size_t v = 3 * lo; v < 3 * hi; v += 3)
          m = std::max(m, data[v] * data[v] + data[v + 1] * data[v + 1] + data[v + 2] * data[v + 2]);
        return m;
      },
      [](float a, float b) { return std::max(a, b); });
  std::ostringstream s;
  s << "field " << grid.describe() << ", max |u| " << std::sqrt(max_len2) << " mm";
  return s.str();
}

}  // namespace mf
