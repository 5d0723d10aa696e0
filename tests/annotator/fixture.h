// A small annotator set-up made in code: an IM-Dial file of N valid one-round dialogues, an
// images folder, a stand-in LSF bundle (the C++ tests do not need the real one), and a server
// running on a free loopback port in a thread.
#pragma once

#include <httplib.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "imdial/annotator/annotator.h"
#include "imdial/formats/imdial_io.h"
#include "support/test_support.h"

namespace imdial::annotator::testing {

namespace fs = std::filesystem;

// Dialogue i: "I am thirsty (dialogue i)"; the asked cup is not the target bottle, answer "No".
inline Record make_record(int i) {
  Record r;
  r.id = "d" + std::to_string(i);
  r.split = Split::kTrain;
  r.image.file = "images/s" + std::to_string(i % 3) + ".png";
  r.image.width = 640;
  r.image.height = 480;
  r.regions = {{{10, 10, 110, 110}, "cup", {}}, {{200, 200, 300, 320}, "bottle", {}}, {{400, 50, 500, 150}, "banana", {}}};
  r.utterance = "I am thirsty (dialogue " + std::to_string(i) + ")";
  r.candidates = {0, 1, 2};
  r.rounds.push_back(Round{0, "Do you want the cup?", "No, something to drink from a bottle.", {1}});
  r.target = 1;
  return r;
}

struct Fixture {
  imdial::testing::TempDir dir;
  fs::path dataset;
  AnnotateOptions options;
  std::vector<Record> records;

  explicit Fixture(int n = 3) {
    dataset = dir / "dialogues.imdial.jsonl";
    for (int i = 0; i < n; ++i) records.push_back(make_record(i));
    EXPECT_TRUE(write_imdial_file(dataset, records).ok());
    fs::create_directories(dir / "images" / "sub");
    for (int i = 0; i < 3; ++i) imdial::testing::spit(dir / "images" / ("s" + std::to_string(i) + ".png"), "\x89PNG fake " + std::to_string(i));
    imdial::testing::spit(dir / "images" / "notes.txt", "not an image");
    imdial::testing::spit(dir / "secret.png", "outside the images folder");
    fs::create_directories(dir / "lsf" / "js");
    fs::create_directories(dir / "lsf" / "css");
    imdial::testing::spit(dir / "lsf" / "js" / "main.js", "window.LabelStudio = function () {};");
    imdial::testing::spit(dir / "lsf" / "css" / "main.css", "body {}");
    options.dataset = dataset;
    options.images_dir = dir / "images";
    options.port = 0;
    options.lsf_dir = dir / "lsf";
    options.web_dir = fs::path(IMDIAL_SOURCE_DIR) / "annotator" / "web";
    options.config_file = fs::path(IMDIAL_SOURCE_DIR) / "data" / "labelstudio" / "imdial.xml";
    options.data_dir = fs::path(IMDIAL_SOURCE_DIR) / "data";
  }
};

// A server running in a thread until destroyed.
class Running {
 public:
  explicit Running(const AnnotateOptions& options) {
    auto s = AnnotatorServer::create(options);
    if (!s) {
      error_ = s.error().str();
      return;
    }
    server_ = std::move(*s);
    thread_ = std::thread([this] { (void)server_->run(); });
    // Ready when it answers (any status). A loaded machine may take a while; a server that never
    // answers fails the test (ok() is false and error() says so), it is not used half-started.
    const auto ceiling = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    for (;;) {
      httplib::Client c("127.0.0.1", server_->port());
      if (c.Get("/api/config")) break;
      if (std::chrono::steady_clock::now() > ceiling) {
        error_ = "the annotator did not answer on port " + std::to_string(server_->port()) + " within 120 s";
        server_->stop();
        thread_.join();
        server_.reset();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~Running() {
    if (server_) server_->stop();
    if (thread_.joinable()) thread_.join();
  }
  bool ok() const { return server_ != nullptr; }
  const std::string& error() const { return error_; }
  AnnotatorServer& server() { return *server_; }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(std::chrono::seconds(20));
    return c;
  }

 private:
  std::unique_ptr<AnnotatorServer> server_;
  std::thread thread_;
  std::string error_;
};

}  // namespace imdial::annotator::testing
