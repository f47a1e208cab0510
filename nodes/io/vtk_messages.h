// Collects the errors VTK objects report (VTK reports failures by printing, not by throwing).
#pragma once
#include <memory>
#include <string>

class vtkObject;

namespace mf::nodes::io {

/// Collects, while alive, the errors and warnings of the VTK objects it watches (and their executives)
/// and the object-less ("generic") messages VTK raises on this thread, instead of printing them. Outside
/// such a scope VTK's messages are printed to stderr as usual (all of VTK's output goes through one
/// output window, installed on first use, which also replaces vtkLogger's stderr printing).
class VtkMessages {
 public:
  VtkMessages();
  ~VtkMessages();
  VtkMessages(const VtkMessages&) = delete;
  VtkMessages& operator=(const VtkMessages&) = delete;

  /// Starts collecting the messages of `object` (kept alive until this is destroyed).
  void watch(vtkObject* object);
  /// The reasons VTK gave for its errors, without source locations, joined by "; ".
  const std::string& errors() const { return errors_; }
  bool failed() const { return !errors_.empty(); }
  /// Warnings (object and generic), joined by "; ".
  const std::string& warnings() const { return warnings_; }
  void add_error(const std::string& reason);
  void add_warning(const std::string& reason);

 private:
  struct Watched;
  std::unique_ptr<Watched> watched_;
  std::string errors_, warnings_;
  VtkMessages* outer_ = nullptr;
};

}  // namespace mf::nodes::io
