// The seed every option struct and simulation of the library takes: one type, so a seed passes
// from one to another unchanged (generators that take 32 bits, std::mt19937, use its low 32 bits).
#pragma once

#include <cstdint>

namespace eyeinhand {

using Seed = std::uint64_t;

}  // namespace eyeinhand
