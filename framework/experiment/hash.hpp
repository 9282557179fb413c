#pragma once
/// \file
/// SHA-256 for content keys: experiment configuration hashes and the resume keys of scene runs,
/// method configurations and (scene run, method) cells.

#include <string>
#include <string_view>

namespace wb {

/// Lower-case hexadecimal SHA-256 (FIPS 180-4) of `data` (64 characters). Uses the x86 SHA
/// extensions when the CPU has them (about 2 GB/s, the recording hash of `bench analyze`), the
/// portable implementation otherwise.
std::string Sha256Hex(std::string_view data);

/// The same digest from the portable implementation only (the reference for tests).
std::string Sha256HexPortable(std::string_view data);

}  // namespace wb
