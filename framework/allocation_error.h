// std::bad_alloc and std::length_error turned into errors that say what ran out and how to fix it.
#pragma once
#include <exception>
#include <optional>
#include <string>

#include "framework/error.h"

namespace mf {

/// What failed, for the help line: a file being read or written, or a node's own computation.
enum class AllocationSite { File, Node };

/// For std::bad_alloc ("memory ran out") or std::length_error ("a size was impossible"), an mf::Error
/// "SUBJECT: memory ran out" (just the reason when `subject` is empty) with a help line for `site`;
/// nullopt for any other exception. Neither raw message ("std::bad_alloc", "vector::_M_default_append")
/// helps a user, so neither is shown.
std::optional<Error> allocation_error(const std::exception& e, const std::string& subject, AllocationSite site);

}  // namespace mf
