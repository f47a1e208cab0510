// Escaping text for XML and HTML (text and double-quoted attribute values): the FEBio writer and the
// HTML report share it.
#pragma once
#include <string>

namespace mf {

/// `&`, `<`, `>` and `"` as entities; everything else as it is.
std::string escape_markup(const std::string& text);

}  // namespace mf
