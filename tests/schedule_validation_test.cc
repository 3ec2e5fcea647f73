// One test per class of bad schedule: each must be refused with a message that names the file,
// the line and the problem. The bad files live in tests/data/bad_schedules/.
#include <gtest/gtest.h>

#include "modules/registry.h"
#include "runtime/config_error.h"
#include "runtime/graph.h"

namespace roost {
namespace {

std::string ErrorFor(const std::string& name) {
  const std::string path = "tests/data/bad_schedules/" + name;
  try {
    Graph::Build(LoadScheduleFile(path), AllModules());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(accepted)";
}

#define EXPECT_ERROR(file, text)                                        \
  do {                                                                  \
    const std::string err = ErrorFor(file);                             \
    EXPECT_NE(err.find(text), std::string::npos) << "got: " << err;     \
  } while (0)

TEST(ScheduleValidationTest, LetDeadlineBeyondThePeriod) {
  EXPECT_ERROR("let_deadline.yaml",
               "let_deadline.yaml:9: instances[2] 'supervisor': deadline_ticks 17 outside [1, 16] (at least "
               "one tick, at most the 60 Hz period)");
}

TEST(ScheduleValidationTest, NonTextKey) {
  EXPECT_ERROR("non_text_key.yaml", "non_text_key.yaml:10: instances[0]: a key must be text");
}

TEST(ScheduleValidationTest, UnknownModule) {
  EXPECT_ERROR("unknown_module.yaml",
               "unknown_module.yaml:7: instance 'est': unknown module 'hover1d.estimater'");
}

TEST(ScheduleValidationTest, UnknownPort) {
  EXPECT_ERROR("unknown_port.yaml",
               "unknown_port.yaml:12: connection 'input.accel -> estimator.acel': module "
               "'hover1d.estimator' (instance 'estimator') has no input port 'acel' (its inputs: "
               "accel (roost.hover1d.AccelSample), altimeter (roost.hover1d.AltimeterSample))");
}

TEST(ScheduleValidationTest, UnknownInstance) {
  EXPECT_ERROR("unknown_instance.yaml", "unknown_instance.yaml:14: connection "
                                        "'estimatr.estimate -> controller.estimate': unknown "
                                        "instance 'estimatr'");
}

TEST(ScheduleValidationTest, TypeMismatch) {
  EXPECT_ERROR("type_mismatch.yaml",
               "type_mismatch.yaml:12: connection 'input.altimeter -> estimator.accel': type "
               "mismatch: input stream 'altimeter' is declared roost.hover1d.AltimeterSample but "
               "'estimator.accel' takes roost.hover1d.AccelSample");
  EXPECT_ERROR("type_mismatch_ports.yaml",
               "type_mismatch_ports.yaml:19: connection 'estimator.estimate -> "
               "sequencer.health': type mismatch: 'estimator.estimate' produces "
               "roost.hover1d.HeightEstimate but 'sequencer.health' takes roost.hover1d.Health");
}

TEST(ScheduleValidationTest, InputWithNoProducer) {
  EXPECT_ERROR("no_producer.yaml",
               "no_producer.yaml:7: instance 'estimator': input 'altimeter' "
               "(roost.hover1d.AltimeterSample) has no producer");
}

TEST(ScheduleValidationTest, InputWithTwoProducers) {
  EXPECT_ERROR("two_producers.yaml",
               "two_producers.yaml:14: connection 'input.accel2 -> estimator.accel': input "
               "'estimator.accel' has two producers (the other is connected at line 13)");
}

TEST(ScheduleValidationTest, UndeclaredCycle) {
  EXPECT_ERROR("undeclared_cycle.yaml",
               "undeclared_cycle.yaml:18: undeclared cycle supervisor -> sequencer -> "
               "supervisor; declare one of its edges with 'delay: 1'");
}

TEST(ScheduleValidationTest, ConsumerBeforeProducerWithoutDelay) {
  EXPECT_ERROR("missing_delay.yaml",
               "missing_delay.yaml:15: consumer 'controller' runs before producer 'sequencer' "
               "in the tick order");
}

TEST(ScheduleValidationTest, RateOutsideAllowedSet) {
  EXPECT_ERROR("bad_rate.yaml",
               "bad_rate.yaml:7: instances[0] 'estimator': rate_hz 100 is not one of 1000, 200, "
               "60, 20");
  EXPECT_ERROR("bad_group_rate.yaml",
               "bad_group_rate.yaml:3: groups[0]: rate_hz 50 is not one of 1000, 200, 60, 20");
}

TEST(ScheduleValidationTest, BadParameterNamesKey) {
  EXPECT_ERROR("bad_param.yaml",
               "bad_param.yaml:9: sequencer.params.hover_altitude_m: value -2 outside [0.2, "
               "100] m");
  EXPECT_ERROR("unknown_param.yaml",
               "unknown_param.yaml:9: sequencer.params.hover_alt: unknown parameter");
}

TEST(ScheduleValidationTest, ShapeErrors) {
  EXPECT_ERROR("unknown_key.yaml", "unknown_key.yaml:4: instances[0]: unknown key 'rate'");
  EXPECT_ERROR("bad_endpoint.yaml",
               "bad_endpoint.yaml:8: connections[0]: 'from' must be 'instance.port', got "
               "'estimator'");
  EXPECT_ERROR("bad_delay.yaml", "bad_delay.yaml:10: connections[0]: delay must be 0 or 1 tick");
  EXPECT_ERROR("duplicate_instance.yaml",
               "duplicate_instance.yaml:7: instances[1]: instance name 'a' used twice");
  EXPECT_ERROR("syntax.yaml", "syntax.yaml:5: YAML syntax");
  EXPECT_ERROR("missing_file.yaml", "missing_file.yaml: cannot open schedule file");
}

TEST(ScheduleValidationTest, ShippedSchedulesAreValid) {
  for (const char* f : {"schedules/hover1d_stack.yaml", "schedules/hover1d_world.yaml", "schedules/roost_companion.yaml",
                        "schedules/world_6dof_fc.yaml", "schedules/vehicle_drivers.yaml"}) {
    EXPECT_NO_THROW(Graph::Build(LoadScheduleFile(f), AllModules())) << f;
  }
}

// `extends:` (runtime/schedule.h): the base's documents then the extension's, each message naming
// the file and line the problem is in.
TEST(ScheduleValidationTest, ExtensionAddsToItsBase) {
  const Schedule base = LoadScheduleFile("schedules/roost_stack.yaml");
  const Schedule s = LoadScheduleFile("examples/custom_module/wind_stack.yaml");
  EXPECT_EQ(s.name, "roost_stack_with_wind");
  EXPECT_EQ(s.world, base.world);
  EXPECT_EQ(s.drivers, base.drivers);  // resolved against the base's directory
  EXPECT_EQ(base.drivers, "schedules/vehicle_drivers.yaml");
  ASSERT_EQ(s.instances.size(), base.instances.size() + 1);
  EXPECT_EQ(s.instances.back().name, "wind");
  EXPECT_EQ(s.connections.size(), base.connections.size() + 1);
  EXPECT_EQ(s.log.record.size(), base.log.record.size() + 1);
  EXPECT_EQ(s.groups.size(), base.groups.size());
  ASSERT_EQ(s.plugins.size(), 1u);
  // The recorded text carries the base, so a replay needs no other file.
  EXPECT_EQ(s.text.rfind(base.text, 0), 0u);
  EXPECT_NE(s.text.find("\n---\n"), std::string::npos);
  // A line of the extension is named in the extension's own numbering.
  EXPECT_EQ(s.At(s.instances.back().line), "examples/custom_module/wind_stack.yaml:9: ");
  EXPECT_EQ(s.At(s.instances.front().line).rfind("schedules/roost_stack.yaml:", 0), 0u);
}

TEST(ScheduleValidationTest, ExtensionMayNotRedefineGroups) {
  EXPECT_ERROR("extends_bad_key.yaml", "extends_bad_key.yaml:4: schedule (extending roost_stack): unknown key 'groups'");
}

TEST(ScheduleValidationTest, ExtensionInstanceNamedLikeABaseInstance) {
  EXPECT_ERROR("extends_duplicate_instance.yaml",
               "extends_duplicate_instance.yaml:6: instances[");
  EXPECT_ERROR("extends_duplicate_instance.yaml", "instance name 'estimator' used twice");
}

TEST(ScheduleValidationTest, ExtensionConnectionNamedWithItsLine) {
  EXPECT_ERROR("extends_bad_connection.yaml", "extends_bad_connection.yaml:5: ");
  EXPECT_ERROR("extends_bad_connection.yaml", "nobody");
}

// `remove:` (issue 21's companion role): a base's instance taken out with everything naming it,
// and `unconnected:`, an input left without a producer by name.
TEST(ScheduleValidationTest, ExtensionRemovesFromItsBase) {
  const Schedule base = LoadScheduleFile("schedules/roost_stack.yaml");
  const Schedule s = LoadScheduleFile("schedules/roost_companion.yaml");
  for (const ScheduleInstance& i : s.instances) EXPECT_NE(i.name, "attitude");
  for (const ScheduleConnection& c : s.connections) {
    EXPECT_NE(c.from.instance, "attitude");
    EXPECT_NE(c.to.instance, "attitude");
  }
  for (const ScheduleOutput& o : s.outputs) EXPECT_NE(o.name, "motors");
  for (const ScheduleRecord& r : s.log.record) EXPECT_NE(r.channel, "attitude.status");
  EXPECT_EQ(s.inputs.size(), base.inputs.size() + 1);
  EXPECT_EQ(s.inputs.back().name, "fc");
  EXPECT_EQ(s.world, "schedules/world_6dof_fc.yaml");  // its own world, against its own directory
  EXPECT_EQ(s.drivers, base.drivers);                 // and the base's vehicle drivers
  // The other instances keep their own parameters (removal copies, never assigns, YAML nodes).
  for (const ScheduleInstance& i : s.instances) {
    for (const ScheduleInstance& b : base.instances) {
      if (i.name == b.name) {
        EXPECT_EQ(YAML::Dump(i.params), YAML::Dump(b.params)) << i.name;
      }
    }
  }
  EXPECT_NO_THROW(Graph::Build(s, AllModules()));
  const Schedule w = LoadScheduleFile("schedules/world_6dof_fc.yaml");
  ASSERT_EQ(w.unconnected.size(), 2u);
  EXPECT_NO_THROW(Graph::Build(w, AllModules()));
}

TEST(ScheduleValidationTest, RemovingWhatTheBaseLacks) {
  EXPECT_ERROR("extends_remove_unknown.yaml",
               "extends_remove_unknown.yaml:5: remove.instances: no instance 'atitude' in the base");
  EXPECT_ERROR("extends_remove_leaves_consumer.yaml",
               "instance 'rotor_monitor': input 'control_status' (roost.control.ControlStatus) has no producer");
}

TEST(ScheduleValidationTest, UnconnectedMustBeAnUnfedInput) {
  EXPECT_ERROR("unconnected_has_producer.yaml", "unconnected_has_producer.yaml:5: unconnected: 'estimator.imu' has a producer");
  EXPECT_ERROR("unconnected_not_an_input.yaml",
               "unconnected_not_an_input.yaml:5: unconnected: 'estimator.nav' is not an input port of an instance");
}

// yaml-cpp 0.7's LoadAll never returns on this input (libFuzzer, schedule target); the
// documents are split by hand and each loaded alone.
TEST(ScheduleValidationTest, InputThatHangsYamlLoadAllIsRefused) {
  EXPECT_ERROR("fuzz_loadall_hang.yaml", "fuzz_loadall_hang.yaml: a schedule must be a YAML map");
}

TEST(ScheduleValidationTest, PluginNotFound) {
  EXPECT_ERROR("plugin_missing.yaml", "plugin_missing.yaml:5: plugins: libroost_no_such_plugin.so: cannot read plugin file (looked in ROOST_PLUGIN_PATH");
}

TEST(ScheduleValidationTest, SharedLibraryThatIsNotAPlugin) {
  EXPECT_ERROR("plugin_not_roost.yaml", "plugin_not_roost.yaml:5: plugins: /usr/lib/x86_64-linux-gnu/libz.so.1: not a Roost plugin");
}

}  // namespace
}  // namespace roost
