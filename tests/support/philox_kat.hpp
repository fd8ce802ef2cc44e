#pragma once
// The known-answer vectors of Philox4x32-10 published with Random123 (file
// kat_vectors of the Random123 distribution), for the host and device tests.
#include "rng/philox.hpp"

namespace strata::test {

struct Kat {
  PhiloxCounter ctr;
  PhiloxKey key;
  PhiloxCounter out;
};

const Kat kKat[] = {
    {{0, 0, 0, 0}, {0, 0}, {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}},
    {{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff},
     {0xffffffff, 0xffffffff},
     {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}},
    {{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},
     {0xa4093822, 0x299f31d0},
     {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}},
};

}  // namespace strata::test
