include(GoogleTest)

# ../shared/data beside the checkout; tests that need it skip with a message when it is absent.
get_filename_component(PARALLAX_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_library(parallax_test_support STATIC support/test_support.cpp)
target_include_directories(parallax_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(parallax_test_support PUBLIC GTest::gtest parallax::base PRIVATE parallax_options)
target_compile_definitions(parallax_test_support PRIVATE
  PARALLAX_SHARED_DATA="${PARALLAX_SHARED_DATA}" PARALLAX_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_compile_definitions(parallax_test_support PUBLIC PARALLAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One GoogleTest binary per core module; each test case is its own ctest entry.
function(parallax_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE parallax_test_support GTest::gtest_main parallax_options ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 300)
endfunction()

parallax_test(test_param SOURCES core/param/test_value.cpp core/param/test_strings.cpp LIBS parallax::base)
parallax_test(test_config SOURCES core/config/test_config.cpp LIBS parallax::config)
parallax_test(test_capture SOURCES core/capture/test_sources.cpp core/capture/test_v4l2.cpp
              LIBS parallax::capture opencv_imgcodecs opencv_videoio opencv_imgproc)
parallax_test(test_calib SOURCES core/calib/test_calibration.cpp core/calib/test_self_mask.cpp
              LIBS parallax::calib parallax::capture opencv_calib3d opencv_features2d opencv_imgcodecs opencv_imgproc)
parallax_test(test_sim SOURCES core/sim/test_sim.cpp LIBS parallax::sim parallax::calib nlohmann_json::nlohmann_json opencv_imgcodecs)
parallax_test(test_stereo SOURCES core/stereo/test_local_matchers.cpp core/stereo/test_sgm.cpp core/stereo/test_self_occlusion.cpp core/stereo/reference_matcher.cpp
              LIBS parallax::stereo opencv_imgproc opencv_imgcodecs)
parallax_test(test_filter SOURCES core/filter/test_filters.cpp LIBS parallax::filter parallax::capture parallax::stereo)
parallax_test(test_obstacle SOURCES core/obstacle/test_obstacles.cpp LIBS parallax::obstacle parallax::sim parallax::calib opencv_calib3d opencv_imgproc)
parallax_test(test_ground SOURCES core/ground/test_ground.cpp core/ground/test_ground_rematch.cpp LIBS parallax::ground parallax::sim)
parallax_test(test_eval SOURCES core/eval/test_eval.cpp core/eval/test_derived_truth.cpp LIBS parallax::eval nlohmann_json::nlohmann_json opencv_imgcodecs)
parallax_test(test_mavlink SOURCES core/mavlink/test_mavlink.cpp LIBS parallax::mavlink)
parallax_test(test_flight SOURCES core/flight/test_flight.cpp core/flight/test_flight_runtime.cpp LIBS parallax::flight parallax::capture parallax::sim)
parallax_test(test_tune SOURCES core/tune/test_tune.cpp LIBS parallax::tune)
parallax_test(test_deploy SOURCES core/deploy/test_bundle.cpp LIBS parallax::deploy)
parallax_test(test_pipeline SOURCES core/pipeline/test_pipeline.cpp core/pipeline/test_quality.cpp core/pipeline/test_recorder.cpp
              core/pipeline/test_engine.cpp
              LIBS parallax::core nlohmann_json::nlohmann_json)

add_subdirectory(cli)
add_subdirectory(mavlink)
add_subdirectory(arch)
add_subdirectory(fuzz)

if(PARALLAX_BUILD_GUI)
  parallax_test(test_cloud SOURCES core/cloud/test_cloud.cpp LIBS parallax::cloud)
  add_subdirectory(ui)
endif()

# Micro-benchmarks (Google Benchmark): built, never run by ctest (skipped where Google Benchmark is absent,
# e.g. the arm64 cross build's sysroot).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(bench_kernels bench/bench_kernels.cpp)
  target_link_libraries(bench_kernels PRIVATE parallax::stereo parallax::ground parallax::filter parallax::sim benchmark::benchmark opencv_imgproc parallax_options)
endif()

if(PARALLAX_BUILD_GUI)
  # GUI latency (slider change on a paused frame to redrawn views): run by hand under xvfb-run.
  add_executable(bench_ui_latency bench/bench_ui_latency.cpp)
  target_link_libraries(bench_ui_latency PRIVATE parallax::ui parallax_options)
endif()

# Debian packages: built with CPack, unpacked into a clean prefix, run from there.
if(PARALLAX_BUILD_GUI)
  add_test(NAME packaging.debs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/test_packages.sh ${CMAKE_BINARY_DIR}
                                       ${CMAKE_CURRENT_BINARY_DIR}/tmp/packaging)
  set_tests_properties(packaging.debs PROPERTIES TIMEOUT 600 LABELS packaging RUN_SERIAL TRUE)
endif()
