# Offline calibration (Ceres): the pad's tag bundle and the sensor extrinsics.
add_library(roost_calibration_core core/bundle_calibration.cc core/mag_calibration.cc
  core/lever_arm_calibration.cc core/camera_mount_calibration.cc core/camera_intrinsics_calibration.cc
  core/statistics.cc)
target_include_directories(roost_calibration_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/roost>)
target_link_libraries(roost_calibration_core PUBLIC Eigen3::Eigen Ceres::ceres opencv_core opencv_calib3d)
roost_test(bundle_calibration_test SOURCES tests/bundle_calibration_test.cc
  LIBS roost_calibration_core roost_vision_core roost_sim_core)
roost_test(mag_calibration_test SOURCES tests/mag_calibration_test.cc LIBS roost_calibration_core)
roost_test(lever_arm_calibration_test SOURCES tests/lever_arm_calibration_test.cc LIBS roost_calibration_core)
roost_test(camera_mount_calibration_test SOURCES tests/camera_mount_calibration_test.cc LIBS roost_calibration_core)
roost_test(camera_intrinsics_calibration_test SOURCES tests/camera_intrinsics_calibration_test.cc
  LIBS roost_calibration_core)
