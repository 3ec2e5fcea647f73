# Vision-based precision landing (paper §III-B): rectification, AprilTag bundle detection, bundle
# PnP with LM, RLS pad filter (pure core).
add_library(roost_vision_core core/vision.cc core/ippe.cc core/flow.cc)
target_include_directories(roost_vision_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_vision_core PUBLIC Eigen3::Eigen roost_math_core opencv_core opencv_imgproc opencv_calib3d
  apriltag::apriltag apriltag::apriltag-utils)
roost_test(vision_core_test SOURCES tests/vision_test.cc LIBS roost_vision_core roost_sim_core)
roost_test(ippe_test SOURCES tests/ippe_test.cc LIBS roost_vision_core)

add_library(roost_vision vision_module.cc)
target_link_libraries(roost_vision PUBLIC roost_runtime roost_vision_core)
roost_test(vision_module_test SOURCES tests/vision_module_test.cc LIBS roost_vision roost_sim_core)
roost_test(flow_test SOURCES tests/flow_test.cc LIBS roost_vision_core roost_sim_core)
