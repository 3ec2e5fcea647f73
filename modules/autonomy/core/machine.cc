#include "modules/autonomy/core/machine.h"

namespace roost::autonomy {

bool Allowed(const MachineSpec& m, int32_t from, int32_t to) {
  for (int32_t i = 0; i < m.num_transitions; ++i) {
    if (m.transitions[i].from == from && m.transitions[i].to == to) return true;
  }
  return false;
}

std::string DotCluster(const MachineSpec& m, const char* prefix) {
  std::string s = std::string("  subgraph cluster_") + m.name + " {\n    label=\"" + m.name + "\";\n";
  for (int32_t i = 0; i < m.num_states; ++i) {
    s += std::string("    ") + prefix + m.state_names[i] + " [label=\"" + m.state_names[i] + "\"];\n";
  }
  for (int32_t i = 0; i < m.num_transitions; ++i) {
    const Transition& t = m.transitions[i];
    s += std::string("    ") + prefix + m.state_names[t.from] + " -> " + prefix + m.state_names[t.to] +
         " [label=\"" + t.when + "\"];\n";
  }
  return s + "  }\n";
}

}  // namespace roost::autonomy
