// Reader options shared by every file format: "units" and "scale" turn the file's lengths into mm;
// "allow_outside_data" lets a header name data files outside its folder.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "framework/registry.h"

namespace mf::nodes::io {

/// The factor that turns the file's lengths into millimetres: the "units" option (m, cm, mm, um) or,
/// without it, `file_units_to_mm` (what the file itself declares, e.g. NIfTI xyzt_units; 1 for mesh
/// formats, which declare nothing), times the "scale" option (default 1). Any other key is an error,
/// except those in `more_keys` (the options of one kind of file, e.g. a mesh's allow_empty).
double length_scale(const ReadOptions& options, const std::filesystem::path& path, double file_units_to_mm = 1.0,
                    const std::vector<std::string>& more_keys = {});

/// The mesh option "allow_empty" ("true" or "false", default false): whether a mesh without nodes or
/// elements is meant, rather than a sign of a wrong or damaged file. Another value is an error.
bool allow_empty(const ReadOptions& options, const std::filesystem::path& path);

/// The "allow_outside_data" option (true or false, default false): whether a header may name a data
/// file outside its own folder (a MetaImage's ElementDataFile). Throws mf::Error for another value.
bool allow_outside_data(const ReadOptions& options, const std::filesystem::path& path);

/// The ReadOptions that make a reader multiply lengths by `scale` (empty when scale is 1).
ReadOptions scale_options(double scale);

}  // namespace mf::nodes::io
