// The module API (F Prime "component"): a module declares typed ports and a typed parameter
// struct in its constructor, and the scheduler calls Step(ctx) when its rate group fires.
//
// Rules a module keeps (DESIGN.md §3 rule 1): Step() is a function of the module's own state, its
// inputs this tick, its parameters and the tick context. No clock reads, threads, I/O, globals or
// unseeded randomness; in the 1 kHz group, no heap allocation.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "runtime/params.h"
#include "runtime/port.h"
#include "runtime/time.h"
#include "runtime/wire.h"

namespace roost {

class IoFacility;

class Module {
 public:
  virtual ~Module() = default;
  virtual void Step(const TickContext& ctx) = 0;

  // Snapshot of everything Step() depends on besides inputs and parameters, wire-encoded. The
  // replay engine restores it to replay from the middle of a log.
  virtual std::string SaveState() const { return {}; }
  virtual bool LoadState(std::string_view /*bytes*/) { return true; }
  virtual uint64_t StateDigest() const { return 0; }
};

// A module whose whole state is one reflected struct `state_`: snapshot, restore and digest
// come from the struct's field list.
template <Reflected State>
class StatefulModule : public Module {
 public:
  std::string SaveState() const override { return wire::Encode(state_); }
  bool LoadState(std::string_view bytes) override {
    State s{};
    if (!wire::Decode(bytes, &s)) return false;
    state_ = s;
    return true;
  }
  uint64_t StateDigest() const override { return DigestOf(state_); }

 protected:
  State state_{};
};

struct PortDecl {
  enum class Dir { kInput, kOutput };
  std::string name;
  Dir dir;
  const MessageType* type;
  void* port;                                      // Input<T>* or Output<T>*
  void (*bind)(void* port, Channel* ch);  // sets the port's channel pointer
};

// Handed to a module's constructor: its identity, its parameter overrides and the port table.
class ModuleInit {
 public:
  ModuleInit(std::string instance, std::string module_type, YAML::Node param_overrides,
             ParamContext param_ctx, uint64_t run_seed = 0)
      : run_seed_(run_seed),
        instance_(std::move(instance)),
        module_type_(std::move(module_type)),
        overrides_(std::move(param_overrides)),
        param_ctx_(std::move(param_ctx)) {}

  const std::string& instance() const { return instance_; }
  const std::string& module_type() const { return module_type_; }
  // The run's seed mixed with this instance's name: each noise source gets its own stream, and
  // renaming or adding an instance does not shift the others.
  uint64_t seed() const;
  uint64_t run_seed() const { return run_seed_; }

  template <Reflected P>
  P Params() {
    P p = LoadParams<P>(overrides_, param_ctx_);
    effective_params_yaml_ = ParamsToYaml(p);
    params_schema_ = ParamsSchema(p);
    params_type_ = TypeName<P>();
    return p;
  }

  template <Reflected T>
  void Declare(std::string_view name, Input<T>* in) {
    ports_.push_back({std::string(name), PortDecl::Dir::kInput, &MessageTypeOf<T>(), in,
                      [](void* p, Channel* ch) {
                        static_cast<Input<T>*>(p)->ch_ = static_cast<TypedChannel<T>*>(ch);
                      }});
  }
  template <Reflected T>
  void Declare(std::string_view name, Output<T>* out) {
    ports_.push_back({std::string(name), PortDecl::Dir::kOutput, &MessageTypeOf<T>(), out,
                      [](void* p, Channel* ch) {
                        static_cast<Output<T>*>(p)->ch_ = static_cast<TypedChannel<T>*>(ch);
                      }});
  }

  // The runtime's I/O facility, for drivers (runtime/io_facility.h); never null in a graph.
  IoFacility& io() const { return *io_; }
  void set_io(IoFacility* io) { io_ = io; }

  std::vector<PortDecl>& ports() { return ports_; }
  const std::string& effective_params_yaml() const { return effective_params_yaml_; }
  std::string_view params_type() const { return params_type_; }
  const std::string& params_schema() const { return params_schema_; }

 private:
  uint64_t run_seed_;
  std::string instance_;
  std::string module_type_;
  YAML::Node overrides_;
  ParamContext param_ctx_;
  std::vector<PortDecl> ports_;
  std::string effective_params_yaml_;
  std::string params_schema_;
  std::string_view params_type_;
  IoFacility* io_ = nullptr;
};

using ModuleFactory = std::unique_ptr<Module> (*)(ModuleInit& init);

struct ModuleSpec {
  std::string type;     // "hover1d.plant"
  std::string summary;  // one line for `roost modules`
  ModuleFactory factory;
};

// Explicit list of module types (no static-initialiser registration, which a static-library
// link silently drops). modules/registry.cc fills it.
class ModuleRegistry {
 public:
  void Add(ModuleSpec spec);
  const ModuleSpec* Find(std::string_view type) const;
  const std::vector<ModuleSpec>& all() const { return specs_; }

 private:
  std::vector<ModuleSpec> specs_;
};

template <class M>
std::unique_ptr<Module> Make(ModuleInit& init) {
  return std::make_unique<M>(init);
}

}  // namespace roost
