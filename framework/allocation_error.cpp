#include "framework/allocation_error.h"

#include <new>
#include <stdexcept>

namespace mf {

std::optional<Error> allocation_error(const std::exception& e, const std::string& subject, AllocationSite site) {
  const bool out_of_memory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
  if (!out_of_memory && !dynamic_cast<const std::length_error*>(&e)) return std::nullopt;
  const std::string reason =
      out_of_memory ? "memory ran out" : "a size was impossible (an array larger than memory can address)";
  std::string help;
  if (site == AllocationSite::File)
    help = out_of_memory
               ? "the file is damaged (a header asking for a huge size) or larger than the free memory: check it "
                 "with `morphflow info`; --max-memory SIZE refuses oversized files up front with the size they ask for"
               : "the file is probably damaged (a header with an absurd size): check it with `morphflow info`, or "
                 "export it again";
  else
    help = out_of_memory
               ? "the node needs more memory than is free: check the sizes of its inputs and params, free memory, "
                 "or run fewer nodes at once (--threads 1)"
               : "a param or an input asks for an absurd size: check them (a damaged input file is the usual cause)";
  return Error(subject.empty() ? reason : subject + ": " + reason, help);
}

}  // namespace mf
