// Small text helpers shared by every layer.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace imdial {

// Levenshtein distance (insertions, deletions, substitutions), for "did you mean" hints.
std::size_t edit_distance(std::string_view a, std::string_view b);

// "a,b,c,d" as given on a command line (a box, intrinsics, four bins): four comma-separated numbers
// as std::from_chars reads them (nan and inf included: the caller judges the values), with the text
// of each; empty unless every field is exactly one number.
struct FourNumbers {
  std::array<std::string_view, 4> tokens;
  std::array<double, 4> values{};
};
std::optional<FourNumbers> split_four_numbers(std::string_view text);

// "1 task", "2 tasks", "0 tasks": a count with its noun (`many` when not the noun + "s").
std::string plural(std::size_t n, std::string_view one, std::string_view many = {});

}  // namespace imdial
