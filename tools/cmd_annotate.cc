// imdial annotate: the local web annotator over one IM-Dial file (annotator/README.md).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/annotator/annotator.h"

namespace imdial::tools {

int run_annotate(int argc, char** argv) {
  annotator::AnnotateOptions opt;
  opt.data_dir = data_dir();
  opt.config_file = opt.data_dir / "labelstudio" / "imdial.xml";
  opt.lsf_dir = share_dir() / "annotator" / "lsf";  // installed, or the build tree's mirror
  opt.web_dir = share_dir() / "annotator" / "web";
  CommandApp app("annotate",
                 "Review and correct an IM-Dial file in the browser (Label Studio Frontend). Every save is "
                 "validated and written to DATASET atomically; stop with Ctrl-C.");
  app.add_option("dataset", opt.dataset, "the IM-Dial file to edit in place")->required();
  app.add_option("--images", opt.images_dir, "folder holding the images; nothing outside it is served")->required();
  add_media_root_options(app, opt.roots, false);
  add_option_with_default(app, "--host", opt.host, "address to bind (default {}; any other needs --token)");
  add_option_with_default(app, "--port", opt.port, "port (default {}; 0 = any free port)");
  app.add_option("--token", opt.token, "secret the page must send with every request");
  app.add_option("--config", opt.config_file, "labeling config (default data/labelstudio/imdial.xml)");
  app.add_option("--lsf-dir", opt.lsf_dir, "the Label Studio Frontend bundle's build/static folder (default: share/imdial/annotator/lsf)");
  add_option_with_default(app, "--max-body-bytes", opt.max_body_bytes, "largest request body in bytes (default {})");
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto st = annotator::annotate(opt, [](const std::string& url) {
    std::cout << "imdial annotate: serving at " << url << " (Ctrl-C to stop)" << std::endl;
  });
  if (!st) return report_error(st.error());
  return 0;
}

}  // namespace imdial::tools
