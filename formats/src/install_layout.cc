#include "imdial/formats/install_layout.h"

#include <dlfcn.h>

#include <cstdlib>
#include <system_error>

namespace imdial {
namespace {

std::filesystem::path from_env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::filesystem::path(v) : std::filesystem::path();
}

// The install root, or where it would be for a program in P/bin (named in messages when missing).
std::filesystem::path root_or_expected() {
  if (auto root = install_root()) return *root;
  const auto dir = code_dir();
  return dir ? dir->parent_path() : std::filesystem::path("..");
}

}  // namespace

std::optional<std::filesystem::path> program_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return std::nullopt;
  return exe.parent_path();
}

std::optional<std::filesystem::path> code_dir() {
  // The shared object this code was linked into (the Python module), when it is one: a Python
  // program's /proc/self/exe is the interpreter, which says nothing about where imdial is.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&code_dir), &info) && info.dli_fname) {
    const std::string_view name(info.dli_fname);
    if (name.ends_with(".so") || name.find(".so.") != std::string_view::npos) {
      std::error_code ec;
      const auto file = std::filesystem::canonical(name, ec);
      if (!ec) return file.parent_path();
    }
  }
  return program_dir();
}

std::optional<std::filesystem::path> install_root() {
  const auto dir = code_dir();
  if (!dir) return std::nullopt;
  std::filesystem::path p = *dir;
  for (int up = 0; up < 4 && p.has_relative_path(); ++up) {
    p = p.parent_path();
    std::error_code ec;
    if (std::filesystem::is_directory(p / IMDIAL_INSTALL_DATADIR / "imdial", ec)) return p;
  }
  return std::nullopt;
}

std::filesystem::path share_dir() { return root_or_expected() / IMDIAL_INSTALL_DATADIR / "imdial"; }

std::filesystem::path data_dir() {
  auto env = from_env("IMDIAL_DATA_DIR");
  return env.empty() ? share_dir() / "data" : env;
}

std::filesystem::path image_codecs_module() {
  auto env = from_env("IMDIAL_IMAGE_CODECS");
  return env.empty() ? root_or_expected() / IMDIAL_INSTALL_LIBDIR / "imdial" / IMDIAL_IMAGE_CODECS_FILE : env;
}

}  // namespace imdial
