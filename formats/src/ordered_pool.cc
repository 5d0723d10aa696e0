#include "imdial/formats/ordered_pool.h"

#include <algorithm>
#include <thread>

namespace imdial {

unsigned default_parse_threads() { return std::clamp(std::thread::hardware_concurrency(), 1u, 8u); }

}  // namespace imdial
