#include "nodes/filter/median.h"

#include <algorithm>
#include <catch2/catch.hpp>

#include "phantoms.h"

using namespace mf;
using namespace mf::nodes::filter;

TEST_CASE("the 3x3 median of a 2D image is exact", "[median]") {
  auto img = std::make_shared<Image>(test::grid_of(3, 3, 1));
  img->data = {9, 1, 8, 2, 7, 3, 6, 4, 5};
  const auto out = median_run({img}, {}, null_context()).filtered;
  CHECK(out->at(1, 1, 0) == 5.0f);                 // median of 1..9
  CHECK(out->at(0, 0, 0) == 7.0f);                 // corner: {9, 1, 2, 7} -> upper median 7
}

TEST_CASE("the 3x3x3 median removes isolated impulses in a volume", "[median]") {
  auto img = std::make_shared<Image>(test::grid_of(6, 5, 4));
  std::fill(img->data.begin(), img->data.end(), 10.0f);
  img->data[img->grid.index(2, 2, 2)] = 255.0f;
  img->data[img->grid.index(0, 0, 0)] = -50.0f;
  const auto out = median_run({img}, {}, null_context()).filtered;
  for (float v : out->data) CHECK(v == 10.0f);
}

TEST_CASE("the median passes the image through when the noise is at or below the threshold", "[median]") {
  auto img = std::make_shared<Image>(test::grid_of(3, 3, 1));
  img->data = {9, 1, 8, 2, 7, 3, 6, 4, 5};
  MedianParams p;
  p.threshold = 5;
  p.noise_sigma = 5;
  CHECK(median_run({img}, p, null_context()).filtered->data == img->data);
  p.noise_sigma = 5.5;
  CHECK(median_run({img}, p, null_context()).filtered->at(1, 1, 0) == 5.0f);
}

TEST_CASE("the vectorised 3x3x3 median equals a sort-based median on random data", "[median]") {
  for (const auto dims : {std::array<std::int64_t, 3>{13, 7, 5}, std::array<std::int64_t, 3>{17, 9, 1}}) {
    auto img = std::make_shared<Image>(test::grid_of(dims[0], dims[1], dims[2]));
    std::uint64_t x = 88172645463325252ull;
    for (auto& v : img->data) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      v = static_cast<float>(x % 1000) / 7.0f;
    }
    const Image out = median3(*img);
    const auto& d = img->grid.dims;
    for (std::int64_t k = 0; k < d[2]; ++k)
      for (std::int64_t j = 0; j < d[1]; ++j)
        for (std::int64_t i = 0; i < d[0]; ++i) {
          std::vector<float> w;
          for (std::int64_t kk = std::max<std::int64_t>(k - 1, 0); kk <= std::min(k + 1, d[2] - 1); ++kk)
            for (std::int64_t jj = std::max<std::int64_t>(j - 1, 0); jj <= std::min(j + 1, d[1] - 1); ++jj)
              for (std::int64_t ii = std::max<std::int64_t>(i - 1, 0); ii <= std::min(i + 1, d[0] - 1); ++ii)
                w.push_back(img->at(ii, jj, kk));
          std::sort(w.begin(), w.end());
          REQUIRE(out.at(i, j, k) == w[w.size() / 2]);
        }
  }
}
