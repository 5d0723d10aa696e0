// imdial relocate: a dataset rewritten for a new place, its relative image and cloud paths
// re-based to reach the same files from there (formats/media_paths.h relocate_dataset).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/media_paths.h"

namespace imdial::tools {

int run_relocate(int argc, char** argv) {
  RelocateOptions opt;
  CommandApp app("relocate",
                 "Write DATASET as OUTPUT with every relative image and cloud path rewritten to reach the same "
                 "file from OUTPUT's folder (absolute paths stay). Every record's files must exist: give "
                 "--image-root / --cloud-root when they are no longer where DATASET's paths say.");
  app.add_option("dataset", opt.input, "IM-Dial file")->required();
  app.add_option("-o,--output", opt.output, "the relocated IM-Dial file (written atomically)")->required();
  add_media_root_options(app, opt.roots, true);
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  std::size_t n = 0;
  auto errors = relocate_dataset(opt, &n);
  if (!errors.empty()) return report_errors_summarised(errors);
  print_records_written(n, opt.output, app.format());
  return 0;
}

}  // namespace imdial::tools
