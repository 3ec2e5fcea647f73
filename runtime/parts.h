// Data parallelism inside one job: a module splits its work into parts that write disjoint
// memory, and the runtime runs them on whatever threads are free (DESIGN.md §3 rule 8).
//
// A part's result must not depend on which thread runs it or in which order the parts run, so
// the job's outputs are the same for any thread count; the runtime only decides where. Without
// a runner (a module stepped inline on the tick thread, or --threads 0) the parts run in order
// on the caller's thread.
#pragma once

namespace roost {

class PartRunner {
 public:
  using PartFn = void (*)(void* arg, int part);
  // Runs fn(arg, k) once for every k in [0, parts) and returns when all have finished; the
  // caller runs parts itself. Never allocates or locks.
  virtual void RunParts(int parts, PartFn fn, void* arg) const = 0;

 protected:
  ~PartRunner() = default;
};

// Runs the parts through `runner`, or in order here when there is none.
inline void RunParts(const PartRunner* runner, int parts, PartRunner::PartFn fn, void* arg) {
  if (runner != nullptr) {
    runner->RunParts(parts, fn, arg);
    return;
  }
  for (int k = 0; k < parts; ++k) fn(arg, k);
}

}  // namespace roost
