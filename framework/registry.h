// The registry of value types, node types, file readers and writers; plugins add to it the same way.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "framework/node_spec.h"
#include "framework/value.h"

namespace mf {

/// Reader options from a graph input or the command line, e.g. {"scale": "0.001"}.
using ReadOptions = std::map<std::string, std::string>;

struct TypeInfo {
  std::string name;
  std::string doc;
  std::function<ValuePtr(ByteReader&)> decode;
};

struct FileReader {
  std::string type;                     ///< value type it produces
  std::vector<std::string> extensions;  ///< lowercase, with the dot: ".nii.gz"
  std::function<ValuePtr(const std::filesystem::path&, const ReadOptions&)> read;
};

/// A writer must leave either the complete file or nothing (use write_atomically).
struct FileWriter {
  std::string type;
  std::vector<std::string> extensions;
  std::function<void(const Value&, const std::filesystem::path&)> write;
};

class Registry {
 public:
  Registry() = default;
  // Readers added by add_native_format refer back to their registry, so it must not be copied.
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  void add_type(TypeInfo info);
  void add(NodeType type);
  void add_reader(FileReader reader);
  void add_writer(FileWriter writer);

  const TypeInfo* find_type(const std::string& name) const;
  const NodeType* find(const std::string& id) const;
  /// The reader/writer for a type and a path, by the longest matching extension; null if none.
  const FileReader* reader_for(const std::string& type, const std::filesystem::path& path) const;
  const FileWriter* writer_for(const std::string& type, const std::filesystem::path& path) const;
  /// Any reader for this path (first registered wins), for `info`/`convert` style use.
  const FileReader* any_reader_for(const std::filesystem::path& path) const;

  const std::map<std::string, NodeType>& nodes() const { return nodes_; }
  const std::map<std::string, TypeInfo>& types() const { return types_; }
  const std::vector<FileReader>& readers() const { return readers_; }
  const std::vector<FileWriter>& writers() const { return writers_; }

  /// The closest known name for a typo (edit distance), or empty.
  static std::string nearest(const std::string& name, const std::vector<std::string>& candidates);

 private:
  std::map<std::string, TypeInfo> types_;
  std::map<std::string, NodeType> nodes_;
  std::vector<FileReader> readers_;
  std::vector<FileWriter> writers_;
};

/// Lowercase extension(s) of a path that a registered reader or writer could match, e.g. ".nii.gz".
bool path_has_extension(const std::filesystem::path& path, const std::string& extension);

/// Runs `write(tmp)` on a temporary path beside `path` with the same extension, then renames it over
/// `path`; on any exception the temporary is removed and the exception rethrown. Creates parent folders.
void write_atomically(const std::filesystem::path& path, const std::string& extension,
                      const std::function<void(const std::filesystem::path&)>& write);

/// The framework's own generic format: any registered type as encoded bytes + zstd (".mfv").
void add_native_format(Registry& registry, const std::string& type);

}  // namespace mf
