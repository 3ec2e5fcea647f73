// What every autonomy state machine shares: the transition table it is checked against and the
// Graphviz diagram drawn from that table (docs/autonomy.dot is generated, never hand-drawn).
#pragma once

#include <cstdint>
#include <string>

namespace roost::autonomy {

// One allowed transition of a pilot: `when` names the guard, for the diagram and the tests.
struct Transition {
  int32_t from;
  int32_t to;
  const char* when;
};

struct MachineSpec {
  const char* name;
  const char* const* state_names;
  int32_t num_states;
  const Transition* transitions;
  int32_t num_transitions;
};

bool Allowed(const MachineSpec& m, int32_t from, int32_t to);
// A `digraph` cluster for one machine (states as nodes, guards as edge labels).
std::string DotCluster(const MachineSpec& m, const char* prefix);

}  // namespace roost::autonomy
