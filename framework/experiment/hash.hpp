#pragma once
/// \file
/// SHA-256 for content keys: experiment configuration hashes and the resume keys of scene runs,
/// method configurations and (scene run, method) cells.

#include <string>
#include <string_view>

namespace wb {

/// Lower-case hexadecimal SHA-256 (FIPS 180-4) of `data` (64 characters).
std::string Sha256Hex(std::string_view data);

}  // namespace wb
