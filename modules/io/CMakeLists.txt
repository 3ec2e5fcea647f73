# Boundary message types (msgs.h) and the home store driver (SQLite).
add_library(roost_io home_store.cc)
target_link_libraries(roost_io PUBLIC roost_runtime SQLite::SQLite3)
roost_test(home_store_test SOURCES tests/home_store_test.cc LIBS roost_io)
