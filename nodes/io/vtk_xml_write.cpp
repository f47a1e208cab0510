#include "nodes/io/vtk_xml_write.h"

#include <vtkDataObject.h>
#include <vtkXMLWriter.h>

#include <string>

#include "framework/error.h"
#include "nodes/io/vtk_messages.h"

namespace mf::nodes::io {

void write_vtk_xml(vtkXMLWriter* writer, vtkDataObject* data, const std::filesystem::path& path) {
  VtkMessages messages;
  messages.watch(writer);
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || messages.failed())
    throw Error("cannot write '" + path.string() + "'" + (messages.failed() ? ": " + messages.errors() : std::string()),
                "check the disk space and that the folder is writable");
}

}  // namespace mf::nodes::io
