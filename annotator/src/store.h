// The annotator's state: the records of the IM-Dial file, their revisions and findings, and the
// save path (LSF result -> record -> validate -> atomic rewrite). Thread-safe: one mutex.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "imdial/annotator/annotator.h"
#include "imdial/formats/error.h"
#include "imdial/formats/record.h"

namespace imdial::annotator {

// An HTTP status and a JSON body.
struct Reply {
  int status = 200;
  std::string body;
};

class Store {
 public:
  static Result<std::unique_ptr<Store>> open(const std::filesystem::path& dataset, const std::filesystem::path& images_dir,
                                             const std::filesystem::path& data_dir, const MediaRoots& roots = {});
  ~Store();

  std::size_t size() const;
  // GET /api/dataset: {file, records:[{index,id,revision,errors,warnings,editable}]}
  Reply list() const;
  // GET /api/records/N: {index,id,revision,editable,reason,image,task,findings}
  Reply get(std::size_t index) const;
  // POST /api/records/N with {"revision":..., "result":[...]}: 200, 400, 404, 409, 422.
  Reply save(std::size_t index, std::string_view body);
  std::size_t saves() const;

  // The image root (canonical) for the server's /img/ handler.
  const std::filesystem::path& images_root() const;

 private:
  struct State;
  Store();
  std::unique_ptr<State> s_;
};

}  // namespace imdial::annotator
