#include "nodes/io/vtk_messages.h"

#include <vtkAlgorithm.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkExecutive.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

#include <iostream>
#include <mutex>
#include <vector>

namespace mf::nodes::io {

namespace {

thread_local VtkMessages* active = nullptr;

// VTK messages look like "ERROR: In /path/file.cxx, line 42\nvtkClass (0x1234): the reason\n\n".
std::string reason_of(const char* text) {
  std::string s = text ? text : "";
  auto paren = s.find("): ");
  if (paren != std::string::npos) s = s.substr(paren + 3);
  else if (auto line = s.find(", line "); line != std::string::npos && s.find('\n', line) != std::string::npos)
    s = s.substr(s.find('\n', line) + 1);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '.')) s.pop_back();
  return s;
}

// The pipeline's own "Algorithm ... returned failure" adds nothing to the algorithm's reason.
bool useful(const std::string& reason) { return !reason.empty() && reason.rfind("Algorithm ", 0) != 0; }

void on_event(vtkObject*, unsigned long event, void* client, void* call) {
  auto* messages = static_cast<VtkMessages*>(client);
  std::string reason = reason_of(static_cast<const char*>(call));
  if (!useful(reason)) return;
  if (event == vtkCommand::ErrorEvent) messages->add_error(reason);
  else messages->add_warning(reason);
}

// Object-less messages (vtkGenericWarningMacro, ...) reach only the output window.
class RoutingWindow : public vtkOutputWindow {
 public:
  static RoutingWindow* New();
  vtkTypeMacro(RoutingWindow, vtkOutputWindow);
  void DisplayText(const char* text) override { std::cerr << (text ? text : "") << std::flush; }
  void DisplayErrorText(const char* text) override {
    if (!active) return DisplayText(text);
    if (auto reason = reason_of(text); useful(reason)) active->add_error(reason);
  }
  void DisplayWarningText(const char* text) override {
    if (!active) return DisplayText(text);
    if (auto reason = reason_of(text); useful(reason)) active->add_warning(reason);
  }
  void DisplayGenericWarningText(const char* text) override { DisplayWarningText(text); }
};
vtkStandardNewMacro(RoutingWindow);

void install_window() {
  static std::once_flag once;
  std::call_once(once, [] {
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);  // the window prints instead
    auto window = vtkSmartPointer<RoutingWindow>::New();
    vtkOutputWindow::SetInstance(window);
  });
}

void append(std::string& list, const std::string& reason) {
  if (list.find(reason) != std::string::npos) return;
  if (!list.empty()) list += "; ";
  list += reason;
}

}  // namespace

struct VtkMessages::Watched {
  vtkSmartPointer<vtkCallbackCommand> callback;
  std::vector<std::pair<vtkSmartPointer<vtkObject>, std::vector<unsigned long>>> objects;
};

VtkMessages::VtkMessages() : watched_(std::make_unique<Watched>()), outer_(active) {
  install_window();
  watched_->callback = vtkSmartPointer<vtkCallbackCommand>::New();
  watched_->callback->SetCallback(on_event);
  watched_->callback->SetClientData(this);
  active = this;
}

VtkMessages::~VtkMessages() {
  active = outer_;
  for (auto& [object, tags] : watched_->objects)
    for (auto tag : tags) object->RemoveObserver(tag);
}

void VtkMessages::watch(vtkObject* object) {
  if (!object) return;
  std::vector<unsigned long> tags{object->AddObserver(vtkCommand::ErrorEvent, watched_->callback),
                                  object->AddObserver(vtkCommand::WarningEvent, watched_->callback)};
  watched_->objects.emplace_back(object, std::move(tags));
  if (auto* algorithm = vtkAlgorithm::SafeDownCast(object)) watch(algorithm->GetExecutive());
}

void VtkMessages::add_error(const std::string& reason) { append(errors_, reason); }
void VtkMessages::add_warning(const std::string& reason) { append(warnings_, reason); }

}  // namespace mf::nodes::io
