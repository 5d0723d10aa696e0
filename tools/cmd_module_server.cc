// imdial module-server: serve a backend over the module process protocol (runtime/PROTOCOL.md).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/runtime/protocol.h"

namespace imdial::tools {

int run_module_server(int argc, char** argv) {
  std::string spec;
  CommandApp app("module-server",
                 "Serve module backend SPEC (e.g. baseline:model.json) on stdin/stdout with the imdial module "
                 "protocol, for `imdial run --modules process:\"imdial module-server --backend ...\"`.");
  app.add_option("--backend", spec, "baseline:MODEL | recorded:FILE | process:CMD")->required();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto backend = runtime::open_backend(spec);
  if (!backend) return report_error(backend.error());
  std::ios::sync_with_stdio(false);
  runtime::ServerInfo info;
  info.name = spec;
  auto s = runtime::serve_modules(**backend, std::cin, std::cout, info);
  (void)(*backend)->close();
  if (!s) return report_error(s.error());
  return 0;
}

}  // namespace imdial::tools
