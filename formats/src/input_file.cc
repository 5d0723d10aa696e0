#include "imdial/formats/input_file.h"

#include <cerrno>
#include <cstring>
#include <sstream>

namespace imdial {
Status check_not_folder(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return file_error(path.string(), "is a folder, not " + std::string(what));
  return {};
}

Status open_input(const std::filesystem::path& path, std::string_view what, std::ifstream& in) {
  if (auto s = check_not_folder(path, what); !s) return s;
  in.open(path, std::ios::binary);
  if (in) return {};
  const int err = errno;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !ec) return file_error(path.string(), "no such file");
  return file_error(path.string(), "cannot open " + std::string(what) + ": " + std::strerror(err));
}

Result<std::string> read_input(const std::filesystem::path& path, std::string_view what, bool allow_empty) {
  std::ifstream in;
  if (auto s = open_input(path, what, in); !s) return s.error();
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return file_error(path.string(), "read error");
  std::string bytes = std::move(ss).str();
  if (bytes.empty() && !allow_empty) return file_error(path.string(), "empty file, not " + std::string(what));
  return bytes;
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) return std::filesystem::equivalent(a, b, ec);
  return std::filesystem::absolute(a, ec).lexically_normal() == std::filesystem::absolute(b, ec).lexically_normal();
}

std::string_view without_bom(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

}  // namespace imdial
