// The registry of value types, node types, file readers and writers; plugins add to it the same way.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "framework/context.h"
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

/// Thrown by a reader whose file is readable but holds a value of another type (e.g. a field where an
/// image was asked for), so that a caller trying several readers can prefer the other errors.
class TypeMismatch : public Error {
 public:
  using Error::Error;
};

/// How many leading bytes of a file a reader's `sniff` sees (fewer when the file is shorter).
constexpr std::size_t kSniffBytes = 512;

/// Reads and writes take a Context for what is not an error: a reader or writer logs a warning as
/// "warning: WHAT" (optionally followed by "\nhelp: HOW"); the run puts it in the report, the CLI prints it.
struct FileReader {
  std::string type;                     ///< value type it produces
  std::vector<std::string> extensions;  ///< lowercase, with the dot: ".nii.gz"
  std::function<ValuePtr(const std::filesystem::path&, const ReadOptions&, const Context&)> read_file;
  /// Optional: true when a file's first bytes look like this format, so that a file without a known
  /// extension (e.g. a git-annex or DataLad symlink's target) is still read.
  std::function<bool(std::span<const char> first_bytes)> sniff;

  /// Calls read_file. Without `ctx` (tests, tools that print nothing) the warnings are dropped.
  ValuePtr read(const std::filesystem::path& path, const ReadOptions& options,
                const Context& ctx = null_context()) const {
    return read_file(path, options, ctx);
  }
};

/// A writer must leave either the complete file or nothing (use write_atomically).
struct FileWriter {
  std::string type;
  std::vector<std::string> extensions;
  std::function<void(const Value&, const std::filesystem::path&, const Context&)> write_file;

  /// Calls write_file. Without `ctx` the warnings are dropped.
  void write(const Value& value, const std::filesystem::path& path, const Context& ctx = null_context()) const {
    write_file(value, path, ctx);
  }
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
  /// The reader for a type and a path: by the longest matching extension of the name given, else (no
  /// reader knows the name) by content, the first registered reader whose `sniff` accepts the file's
  /// first bytes; null if none.
  const FileReader* reader_for(const std::string& type, const std::filesystem::path& path) const;
  /// Every reader that could read this path, whatever its type, in registration order: those of the
  /// longest matching extension, else those whose `sniff` accepts the content. For `info`/`convert`.
  std::vector<const FileReader*> readers_for(const std::filesystem::path& path) const;
  /// The writer for a type and a path, by the longest matching extension; null if none.
  const FileWriter* writer_for(const std::string& type, const std::filesystem::path& path) const;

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

/// For an error's help: the extensions readers know, and those whose files are also recognised by their
/// content whatever their name (`type` empty: every type).
std::string readable_formats(const Registry& registry, const std::string& type = {});

/// `path` made absolute and normal, its existing parts' links resolved (std::filesystem::weakly_canonical);
/// when the system refuses the path (a name longer than the file system allows, a loop of links), the
/// reason goes to `error` and the path is returned made absolute and lexically normal.
std::filesystem::path resolve_path(const std::filesystem::path& path, std::string& error);

/// True when the path's file name ends in `extension` (lowercase, e.g. ".nii.gz"), ignoring case.
bool path_has_extension(const std::filesystem::path& path, const std::string& extension);

/// Runs `write(tmp)` on a temporary path beside `path` with the same extension, then renames it over
/// `path`; on any exception the temporary is removed and the exception rethrown. Creates parent folders.
void write_atomically(const std::filesystem::path& path, const std::string& extension,
                      const std::function<void(const std::filesystem::path&)>& write);

/// The framework's own generic format: any registered type as encoded bytes + zstd (".mfv").
void add_native_format(Registry& registry, const std::string& type);

}  // namespace mf
