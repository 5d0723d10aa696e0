// Helpers of the export tests (export_test.cc, export_prompts_test.cc): the reference prompt set.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>

#include "imdial/converters/export_prompts.h"

namespace imdial::converters::export_fixtures {

inline const std::filesystem::path kPrompts = std::filesystem::path(IMDIAL_SOURCE_DIR) / "data" / "prompts" / "reference.json";

inline PromptSet reference_prompts() {
  auto p = load_prompt_set(kPrompts);
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().str());
  return p.ok() ? *p : PromptSet{};
}

}  // namespace imdial::converters::export_fixtures
