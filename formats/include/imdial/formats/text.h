// Small text helpers shared by every layer.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// `v` rounded to `decimals` places, as the nearest double to that decimal (so it prints as the
// decimal: 0.213413, never 0.21341300000000002; one division of an exact integer is correctly
// rounded, where x1000 then /1000 twice is not).
double round_decimals(double v, int decimals);
// `v` snapped to the nearest multiple of 1e-6 when it is within 1e-9 of it: a pixel coordinate
// computed from Label Studio's percentages (403.00000000000006 from 83.95833333333334 % of 480)
// comes back as what was drawn (403). Farther values are left exact.
double snap_micro(double v);

// Lower-case (ASCII), every byte that is not an ASCII letter or digit becomes a space (bytes of
// UTF-8 sequences are kept as letters), runs of spaces collapsed, trimmed:
// "That's right!" -> "that s right". How category names and answers are compared everywhere.
std::string normalise_words(std::string_view text);

// English plural of one word by rule: +s; +es after s, x, z, ch, sh; consonant+y -> ies;
// f / fe -> ves (also +s, both kept by plural_forms).
std::vector<std::string> plural_forms(std::string_view word);
// Singular guesses of a word that may be plural ("boxes" -> "box"; "batteries" -> "battery"); wrong
// guesses ("boxe") are harmless where they only have to not be other words.
std::vector<std::string> singular_forms(std::string_view word);

// Natural order: runs of digits compare as numbers (learn3 < learn12, ls-9 < ls-10; leading zeros
// only break ties: 7 < 07), everything else byte by byte; a strict weak order.
bool natural_less(std::string_view a, std::string_view b);

// "1 task", "2 tasks", "0 tasks": a count with its noun (`many` when not the noun + "s").
std::string plural(std::size_t n, std::string_view one, std::string_view many = {});

}  // namespace imdial
