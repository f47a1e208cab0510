// Shared by the cohort tests: tiny generated subjects, manifests, and reading a cohort's files.
#pragma once
#include <nlohmann/json.hpp>

#include "../framework/test_support.h"
#include "framework/cohort.h"
#include "nodes/image/phantom.h"

namespace mf::test {

/// tests/cohort/two_images.yaml: inputs fixed and moving, nodes smooth_fixed, smooth_moving, difference
/// (image.arith), misfit, fixed_stats, moving_stats; output difference -> outputs/difference.nii.gz.
inline fs::path two_images_graph() { return fs::path(MF_SOURCE_DIR) / "tests" / "cohort" / "two_images.yaml"; }

/// A 16^3 phantom (2 mm voxels), deformed by `deform_mm`, written as NIfTI; `dims` other than 16 make
/// a subject whose images are not on one grid (image.arith then fails).
inline fs::path write_phantom(const fs::path& path, double deform_mm, int dims = 16) {
  nodes::image::PhantomParams p;
  p.dims = {dims, 16, 16};
  p.seed = 4;
  p.deform_mm = deform_mm;
  write_value(*nodes::image::phantom_run({}, p, null_context()).image, path);
  return path;
}

/// Four subjects s1..s4 against one fixed image; s3's moving image has the wrong grid (broken).
inline fs::path four_subjects(const TempDir& dir, const std::string& extra_header = {},
                              const std::vector<std::string>& extra = {"", "", "", ""}) {
  write_phantom(dir / "data/fixed.nii.gz", 0);
  write_phantom(dir / "data/m1.nii.gz", 1);
  write_phantom(dir / "data/m2.nii.gz", 2);
  write_phantom(dir / "data/m3.nii.gz", 3, 12);
  write_phantom(dir / "data/m4.nii.gz", 4);
  std::string csv = "id,fixed,moving" + extra_header + "\n";
  for (int i = 1; i <= 4; ++i)
    csv += "s" + std::to_string(i) + ",data/fixed.nii.gz,data/m" + std::to_string(i) + ".nii.gz" + extra[i - 1] + "\n";
  return write_file(dir / "manifest.csv", csv);
}

inline nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_file(path)); }

/// node id -> status in a subject's report.
inline std::map<std::string, std::string> subject_statuses(const fs::path& cohort_dir, const std::string& id) {
  std::map<std::string, std::string> out;
  const auto report = read_json(cohort_dir / id / "report.json");
  for (const auto& n : report.at("nodes"))
    out[n.at("id").get<std::string>()] = n.at("status").get<std::string>();
  return out;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace mf::test
