#pragma once
// Where the files imdial reads at run time are, found relative to the running program: the shared
// data (DATADIR/imdial: data/, the annotator's page and the Label Studio Frontend bundle) and the
// image codecs module (LIBDIR/imdial). `cmake --install build --prefix P` puts them under P, and
// the build tree mirrors the same layout under the build folder, so one rule finds them in both
// (README "Install"): the first folder above the program's that holds DATADIR/imdial. No path of
// the machine that built imdial is compiled in; DATADIR and LIBDIR are GNUInstallDirs' relative
// names. Environment overrides: IMDIAL_DATA_DIR (the data folder), IMDIAL_IMAGE_CODECS (the module).
#include <filesystem>
#include <optional>

namespace imdial {

// The folder of the running program (/proc/self/exe), when the system says.
std::optional<std::filesystem::path> program_dir();

// The folder of the code that is running imdial: the Python module's folder when imdial was
// loaded as one (the shared object holding this code), else program_dir().
std::optional<std::filesystem::path> code_dir();

// The install root imdial runs from: the nearest of code_dir()'s parents (up to four levels:
// bin/, tools/ and tests/<folder>/ in the build tree, lib/pythonX.Y/site-packages/imdial/ for the
// Python module) that holds DATADIR/imdial.
std::optional<std::filesystem::path> install_root();

// DATADIR/imdial under the install root; when there is none, where it would be beside the program
// (P/share/imdial for P/bin/imdial), so that messages name the place it was looked for.
std::filesystem::path share_dir();

// $IMDIAL_DATA_DIR when set and not empty, else share_dir()/data: word lists, prompts, the Label
// Studio configs.
std::filesystem::path data_dir();

// The image codecs module: $IMDIAL_IMAGE_CODECS when set and not empty, else
// LIBDIR/imdial/<module> under the install root.
std::filesystem::path image_codecs_module();

}  // namespace imdial
