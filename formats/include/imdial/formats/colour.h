// An 8-bit RGB colour, for the charts (chart.h) and the scene drawings (drawing.h).
#pragma once

#include <cstdint>

namespace imdial {

struct Colour {
  std::uint8_t r = 0, g = 0, b = 0;
};

}  // namespace imdial
