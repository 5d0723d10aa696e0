// Opening an input file: the one place every command opens what it reads, so every command says
// the same thing about a path it cannot read (README, "Exit codes"):
//   FILE: no such file
//   FILE: is a folder, not <what>        (a folder opens as a stream on Linux and fails only when
//                                         read, with "basic_filebuf::xsgetn error": checked first)
//   FILE: cannot open <what>: <reason>
//   FILE: read error
// `what` names what the command expected there, with its article: "an IM-Dial file",
// "a PCD file", "a Label Studio export".
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "imdial/formats/error.h"

namespace imdial {

// Opens `path` for binary reading into `in`.
Status open_input(const std::filesystem::path& path, std::string_view what, std::ifstream& in);

// Reads the whole of `path`. With `allow_empty` false, a file of zero bytes is "FILE: empty
// file, not <what>".
Result<std::string> read_input(const std::filesystem::path& path, std::string_view what, bool allow_empty = true);

// `text` without a leading UTF-8 byte-order mark (editors on Windows write one into text files):
// for the plain lists commands read (--ids, --categories).
std::string_view without_bom(std::string_view text);

// True when `a` and `b` name one file: the same inode when both exist (a symlink or a hard link
// to it counts), else the same normalised absolute path.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

// A folder given where a file is expected: "FILE: is a folder, not <what>"; ok otherwise.
// For inputs that are opened by a library that reports folders badly (OpenCV, PCL).
Status check_not_folder(const std::filesystem::path& path, std::string_view what);

}  // namespace imdial
