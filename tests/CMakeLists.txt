# Cross-module, schedule-level and (later) replay tests. Unit tests live beside their module.
roost_test(schedule_validation_test SOURCES schedule_validation_test.cc LIBS roost_modules)
roost_test(schedule_slots_test SOURCES schedule_slots_test.cc LIBS roost_modules)
roost_test(system_determinism_test SOURCES system_determinism_test.cc LIBS roost_app roost_alloc_counter)

# Determinism lint: no clock reads, unseeded randomness or threads outside runtime/ (and,
# later, the log writer's I/O thread).
add_test(NAME determinism_lint
         COMMAND ${CMAKE_COMMAND} -E env bash ${PROJECT_SOURCE_DIR}/scripts/determinism_lint.sh
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(determinism_lint PROPERTIES LABELS lint)
add_test(NAME determinism_lint_catches_violations
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/determinism_lint.sh --self-test)
set_tests_properties(determinism_lint_catches_violations PROPERTIES LABELS lint)

# The CLI as a user meets it. The main job's airframe (1) is calibrated once (its calibration
# flights, about 40 s) into out/airframes before the tests that fly it.
add_test(NAME main_airframe_calibration COMMAND $<TARGET_FILE:roost> sim --seconds 0.001 --no-log --quiet
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(main_airframe_calibration PROPERTIES LABELS cli FIXTURES_SETUP main_airframe)
add_test(NAME cpu_features_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cpu_features_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cpu_features_replay PROPERTIES LABELS determinism)
# Campaign runs that once failed and were fixed, flown again (issue 17; about 14 s).
add_test(NAME campaign_regressions COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_regressions_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(campaign_regressions PROPERTIES LABELS sitl)
# The world and the stack in two processes over the HIL link (issue 21): TCP for 20 s with a
# bit-exact replay, a refused hello, UDP under garbage (about 40 s, real time).
add_test(NAME hil_link COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(hil_link PROPERTIES LABELS sitl)
# GPS lost in gusts with the pad hidden: the camera's flow bounds the drift (about 25 s).
add_test(NAME flow_sitl COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flow_sitl_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(flow_sitl PROPERTIES LABELS sitl)
# Logs made by earlier builds load and replay through today's schedule (about 1 s).
add_test(NAME old_logs_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/old_log_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(old_logs_replay PROPERTIES LABELS replay)
add_test(NAME plugin_flies_and_replays COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plugin_test.sh
         $<TARGET_FILE:roost> $<TARGET_FILE_DIR:roost_wind>)
set_tests_properties(plugin_flies_and_replays PROPERTIES LABELS cli)
add_test(NAME cli_help COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# Campaigns: local, sharded and indexed-job runs give byte-identical outcomes (about 40 s).
add_test(NAME campaign_shards_merge COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_help PROPERTIES LABELS cli)
# A campaign killed with SIGKILL on the pad and resumed from its checkpoint and stores (about 25 s).
add_test(NAME resume_after_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_kill_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# An independent MCAP + protobuf implementation reads our logs (npm @mcap/core, protobufjs).
add_test(NAME mcap_conformance
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_conformance/conformance_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(mcap_conformance PROPERTIES LABELS conformance)
add_test(NAME foxglove_views
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap_conformance/foxglove_test.sh $<TARGET_FILE:roost>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(foxglove_views PROPERTIES LABELS conformance)

roost_test(replay_test SOURCES replay_test.cc LIBS roost_app LABELS replay)
roost_test(log_schema_test SOURCES log_schema_test.cc LIBS roost_app)

# The 6-DoF stack in the simulated world: sorties, wind, survey, GPS outage, replay.
roost_test(flight_sitl_test SOURCES flight_sitl_test.cc LIBS roost_app roost_alloc_counter LABELS sitl)
roost_test(autonomy_sitl_test SOURCES autonomy_sitl_test.cc LIBS roost_app LABELS sitl)
roost_test(calibration_sim_test SOURCES calibration_sim_test.cc LIBS roost_app)
roost_test(link_kill_test SOURCES link_kill_test.cc LIBS roost_app)
roost_test(companion_test SOURCES companion_test.cc LIBS roost_app LABELS sitl)

# libFuzzer targets of the configuration parsers (clang only; CI runs scripts/fuzz_parsers.sh):
#   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DROOST_FUZZ=ON && cmake --build build-fuzz --target fuzz_parsers
if(ROOST_FUZZ)
  add_custom_target(fuzz_parsers)
  foreach(parser mission:1:roost_mission scenario:2:roost_sim campaign:3:roost_sim schedule:4:roost_runtime)
    string(REPLACE ":" ";" p ${parser})
    list(GET p 0 name)
    list(GET p 1 id)
    list(GET p 2 lib)
    add_executable(${name}_fuzz fuzz/parser_fuzz.cc)
    target_compile_definitions(${name}_fuzz PRIVATE ROOST_FUZZ_PARSER=${id})
    target_link_libraries(${name}_fuzz PRIVATE ${lib})
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(fuzz_parsers ${name}_fuzz)
  endforeach()
  # The MAVLink parser (modules/mavlink), seeded with frames mavlink_tool writes.
  add_dependencies(fuzz_parsers mavlink_fuzz mavlink_tool)
endif()

set_tests_properties(cpu_features_replay flow_sitl cli_help resume_after_kill mcap_conformance foxglove_views
                     PROPERTIES FIXTURES_REQUIRED main_airframe)
