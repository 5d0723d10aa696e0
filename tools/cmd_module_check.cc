// imdial module-check: is a module server right? The handshake and every call of
// runtime/PROTOCOL.md on a built-in scene, one line per check (runtime/README.md).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/runtime/module_check.h"

namespace imdial::tools {

int run_module_check(int argc, char** argv) {
  runtime::ModuleCheckOptions o;
  CommandApp app("module-check",
                 "Drive a module server through the handshake and every call of the module protocol "
                 "(runtime/PROTOCOL.md) on a small built-in scene, and print one line per check: what conforms and "
                 "what does not, then a summary. Exit 0 when everything conforms, 1 when a check fails, 2 on a "
                 "usage error or a command that cannot be started.");
  app.add_option("--modules", o.modules, "process:CMD, the module server to check")->required();
  add_option_with_default(app, "--timeout", o.timeout_seconds, "seconds a call may take before it fails as a timeout (default {})");
  add_option_with_default(app, "--start-timeout", o.start_timeout_seconds,
                          "seconds for the handshake answer, while the server loads its models (default {})");
  add_option_with_default(app, "--tolerance", o.tolerance,
                          "largest difference of two scores of one box that should agree, natural log (default {})");
  app.add_option("--image", o.image, "send this image (boxes scaled to its size) instead of a drawn 640x480 scene");
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  auto report = runtime::check_module_process(o);
  if (!report) return report_error(report.error());
  if (app.format() == OutputFormat::kJson) {
    std::cout << runtime::format_report_json(*report) << '\n';
  } else {
    for (const auto& f : report->findings) std::cout << runtime::format_finding(f) << '\n';
    std::cout << runtime::format_summary(*report) << '\n';
  }
  return exit_code(report->conforms() ? ExitCode::kOk : ExitCode::kFindings);
}

}  // namespace imdial::tools
