// Hashes and encodings: sha256 of bytes or of a file and base64 (over OpenSSL), and FNV-1a, the
// stable hash that seeds are derived from.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "imdial/formats/error.h"

namespace imdial {

// Lower-case hex sha256.
std::string sha256_hex(std::string_view bytes);
Result<std::string> sha256_file(const std::filesystem::path& path);

// Standard base64 with padding, no line breaks.
std::string base64_encode(std::string_view bytes);
Result<std::string> base64_decode(std::string_view text);

// 64-bit FNV-1a of `bytes`, starting from `basis` (the FNV offset basis unless a seed is mixed
// into it). The same on every platform and in every run, so seeds derived from names with it
// (the oracle's answers, the random strategy, the bootstrap's streams) reproduce exactly.
inline constexpr std::uint64_t kFnv1aOffsetBasis = 0xcbf29ce484222325ULL;
std::uint64_t fnv1a_64(std::string_view bytes, std::uint64_t basis = kFnv1aOffsetBasis);

}  // namespace imdial
