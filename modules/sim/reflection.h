// Field lists of sim core structs shared by world modules.
#pragma once

#include "modules/sim/core/random.h"
#include "runtime/reflect.h"

namespace roost {

template <>
struct Reflection<sim::RngState> {
  static constexpr std::string_view kTypeName = "roost.sim.RngState";
  template <class S, class V>
  static void Fields(S& s, V&& v) {
    v(1, "s", s.s, {.doc = "xoshiro256** state"});
    v(2, "has_spare", s.has_spare);
    v(3, "spare", s.spare, {.doc = "cached second normal of the polar pair"});
  }
};

}  // namespace roost
