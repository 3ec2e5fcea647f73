# Logs: protobuf schemas from the C++ field lists, the MCAP writer and reader, the recorder.
add_library(roost_logs mcap.cc schema.cc ring.cc recorder.cc writer_thread.cc log_file.cc
  export.cc log_types.cc foxglove_schemas.cc)
target_link_libraries(roost_logs PUBLIC roost_runtime protobuf::libprotobuf PkgConfig::ZSTD
  ZLIB::ZLIB Threads::Threads)

roost_test(logs_test
  SOURCES tests/mcap_test.cc tests/schema_test.cc tests/ring_test.cc tests/recorder_test.cc
  LIBS roost_logs roost_alloc_counter)
