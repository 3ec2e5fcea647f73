#include "runtime/module.h"

#include <stdexcept>

namespace roost {

void ModuleRegistry::Add(ModuleSpec spec) {
  if (Find(spec.type)) throw std::logic_error("module type registered twice: " + spec.type);
  specs_.push_back(std::move(spec));
}

uint64_t ModuleInit::seed() const {
  uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the instance name
  for (unsigned char c : instance_) h = (h ^ c) * 0x100000001b3ULL;
  uint64_t x = run_seed_ ^ (h * 0xd1342543de82ef95ULL);
  x += 0x9e3779b97f4a7c15ULL;  // one SplitMix64 round
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

const ModuleSpec* ModuleRegistry::Find(std::string_view type) const {
  for (const auto& s : specs_) {
    if (s.type == type) return &s;
  }
  return nullptr;
}

}  // namespace roost
