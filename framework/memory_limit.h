// A process-wide ceiling on one allocation sized by a file, so a corrupt header fails with a message, not bad_alloc.
#pragma once
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

namespace mf {

/// The ceiling in bytes: set_max_memory's value, else the machine's available memory (MemAvailable).
std::uint64_t max_memory();

/// Sets the ceiling (`--max-memory`); 0 returns to the default.
void set_max_memory(std::uint64_t bytes);

/// The product of `factors`, or nullopt when it does not fit in 64 bits (a header's sizes multiplied).
std::optional<std::uint64_t> checked_product(std::initializer_list<std::uint64_t> factors);

/// Throws mf::Error when `bytes` (nullopt: it overflowed) is above max_memory(). `what` says who asks and
/// why, e.g. "'a.nii.gz' (header: 2097152 x 2097152 x 2097152 voxels of 4 bytes)"; the message names it,
/// the size asked for and the limit, and the help names --max-memory.
void require_memory(std::optional<std::uint64_t> bytes, const std::string& what);

}  // namespace mf
