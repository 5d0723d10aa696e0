// `imdial annotate`: a local web annotator that edits one IM-Dial file in the browser, on top of
// the Label Studio Frontend (LSF 1.4.0, data/labelstudio/imdial.xml). annotator/README.md has the
// HTTP API, the revision scheme and the security rules; the contracts in short:
//  * Each record has a revision: the first 16 hex digits of the sha256 of its canonical line
//    (format_imdial_record). A save names the revision it was based on; a stale one gets 409 and
//    nothing is written.
//  * A save is the LSF annotation result of one dialogue. It is turned back into a record with the
//    converters' Label Studio ingester, validated with the rule catalogue (error findings of the
//    record refuse it with 422), and the whole file is rewritten atomically before the reply.
//  * Only records that survive record -> task -> record unchanged are editable (the imdial.xml
//    schema holds one question round); others open read-only, with the reason.
//  * Binds 127.0.0.1 unless `host` says otherwise; any other host needs a token, and a set token is
//    checked on every request. Images are served only from inside `images_dir`; request bodies are
//    limited; only a fixed list of files is served (no directory listings).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "imdial/formats/error.h"
#include "imdial/formats/media_paths.h"
#include "imdial/formats/record.h"

namespace imdial::annotator {

struct AnnotateOptions {
  std::filesystem::path dataset;     // the IM-Dial file edited in place
  std::filesystem::path images_dir;  // every image served must lie inside (after resolving symlinks)
  MediaRoots roots;                  // --image-root: where the records' image paths resolve
  std::string host = "127.0.0.1";
  int port = 8080;                   // 0 = any free port (tests)
  std::string token;                 // required unless host is a loopback address
  std::filesystem::path lsf_dir;     // the LSF bundle's build/static (js/main.js, css/main.css)
  std::filesystem::path web_dir;     // annotator/web (index.html, annotator.js, annotator.css)
  std::filesystem::path config_file; // the labeling config, data/labelstudio/imdial.xml
  std::filesystem::path data_dir;    // the validators' word lists (data/words/)
  std::size_t max_body_bytes = 1 << 20;  // larger request bodies get 413
  int threads = 16;                      // request threads

  Status check() const;
};

// The revision of a record: the first 16 hex digits of the sha256 of format_imdial_record(record).
std::string revision_of(const Record& record);

// True for 127.0.0.1 (and 127.x.y.z), ::1 and localhost.
bool is_loopback_host(const std::string& host);

class AnnotatorServer {
 public:
  // Loads and checks everything (dataset: every line must parse, config, bundle, word lists) and
  // binds the socket; nothing is served until run().
  static Result<std::unique_ptr<AnnotatorServer>> create(const AnnotateOptions& options);
  ~AnnotatorServer();
  AnnotatorServer(const AnnotatorServer&) = delete;
  AnnotatorServer& operator=(const AnnotatorServer&) = delete;

  int port() const;         // the bound port
  std::string url() const;  // http://HOST:PORT/ (with ?token=... when a token is set)
  // Serves until stop() (from another thread). Error when the server could not run.
  Status run();
  void stop();
  std::size_t saves() const;  // successful saves since create()

 private:
  struct Impl;
  explicit AnnotatorServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The command: create, call `ready(url)` (the CLI prints it), serve until the process ends.
// Every save is on disk when its reply is sent, so ending the process loses nothing.
Status annotate(const AnnotateOptions& options, const std::function<void(const std::string& url)>& ready = {});

}  // namespace imdial::annotator
