# The engine: one static library per folder, each naming its own dependencies. No Qt, no VTK.
function(parallax_core_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(parallax_${name} STATIC ${ARG_SOURCES})
  add_library(parallax::${name} ALIAS parallax_${name})
  target_include_directories(parallax_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(parallax_${name} PUBLIC ${ARG_PUBLIC} PRIVATE parallax_options ${ARG_PRIVATE})
endfunction()

parallax_core_library(base
  SOURCES base/log.cpp base/strings.cpp base/pfm.cpp base/thread_pool.cpp base/allocator.cpp base/atomic_file.cpp base/image_header.cpp base/text_file.cpp param/value.cpp
  PUBLIC opencv_core Threads::Threads
  PRIVATE opencv_imgcodecs)

parallax_core_library(config
  SOURCES config/registry.cpp config/config_io.cpp
  PUBLIC parallax::base
  PRIVATE yaml-cpp)

parallax_core_library(capture
  SOURCES capture/source_uri.cpp capture/frame_layout.cpp capture/image_sources.cpp capture/video_sources.cpp capture/gst_capture.cpp
          capture/open_source.cpp capture/sensor_tracks.cpp capture/memory_source.cpp capture/paced_source.cpp capture/v4l2/decode.cpp capture/v4l2/device.cpp
          capture/v4l2/v4l2_source.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc opencv_videoio ${CMAKE_DL_LIBS})

parallax_core_library(calib
  SOURCES calib/calibration.cpp calib/dataset_calibrations.cpp calib/rectifier.cpp calib/calibrate.cpp calib/self_mask.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE opencv_calib3d opencv_imgproc opencv_imgcodecs yaml-cpp)

parallax_core_library(stereo
  SOURCES stereo/disparity.cpp stereo/disparity_colormap.cpp stereo/opencv_matchers.cpp
          stereo/local/local_matchers.cpp stereo/local/local_kernels_hwy.cpp stereo/sgm/sgm_kernels_hwy.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE opencv_calib3d opencv_imgproc hwy::hwy)
# Highway's foreach_target re-includes the kernel file by its path below core/.

parallax_core_library(filter
  SOURCES filter/filters.cpp filter/guided_filter_hwy.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE opencv_imgproc hwy::hwy)

parallax_core_library(obstacle
  SOURCES obstacle/obstacles.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE opencv_imgproc opencv_calib3d)

parallax_core_library(ground
  SOURCES ground/ground.cpp ground/ground_rematch.cpp ground/regions.cpp
  PUBLIC parallax::base opencv_core
  PRIVATE parallax::stereo opencv_imgproc)

parallax_core_library(mavlink
  SOURCES mavlink/mavlink.cpp mavlink/link.cpp mavlink/tlog.cpp
  PUBLIC parallax::base)

find_package(OpenSSL REQUIRED)
parallax_core_library(deploy
  SOURCES deploy/bundle.cpp
  PUBLIC parallax::config parallax::calib parallax::stereo
  PRIVATE OpenSSL::Crypto nlohmann_json::nlohmann_json)

parallax_core_library(sim
  SOURCES sim/scene.cpp sim/clip.cpp
  PUBLIC parallax::base parallax::calib opencv_core
  PRIVATE opencv_imgcodecs nlohmann_json::nlohmann_json)

parallax_core_library(eval
  SOURCES eval/ground_truth.cpp eval/metrics.cpp eval/dataset.cpp eval/obstacle_score.cpp eval/derived_truth.cpp eval/score_images.cpp
  PUBLIC parallax::base parallax::ground opencv_core
  PRIVATE opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json)

parallax_core_library(pipeline
  SOURCES pipeline/pipeline.cpp pipeline/sources.cpp pipeline/runner.cpp pipeline/evaluation.cpp pipeline/engine.cpp
          pipeline/clip_recorder.cpp pipeline/result_io.cpp pipeline/clip_score.cpp
  PUBLIC parallax::config parallax::capture parallax::calib parallax::stereo parallax::eval parallax::filter parallax::obstacle parallax::ground
  PRIVATE parallax::sim nlohmann_json::nlohmann_json Threads::Threads opencv_imgcodecs yaml-cpp)

# The flight link: what the flight controller is sent (sector filter, 3D obstacles, latency).
parallax_core_library(flight
  SOURCES flight/sector_filter.cpp flight/flight_messages.cpp flight/mavlink_output.cpp flight/link_monitor.cpp flight/flight.cpp
  PUBLIC parallax::pipeline parallax::mavlink parallax::deploy)

# The tuner: search spaces over registry keys, the search, its trials and report.
parallax_core_library(tune
  SOURCES tune/search_space.cpp tune/tuner.cpp tune/sweep.cpp
  PUBLIC parallax::pipeline parallax::config
  PRIVATE yaml-cpp opencv_imgproc opencv_imgcodecs)

# Everything an application needs from the engine.
add_library(parallax_core INTERFACE)
add_library(parallax::core ALIAS parallax_core)
target_link_libraries(parallax_core INTERFACE parallax::pipeline parallax::sim parallax::config parallax::eval parallax::deploy parallax::mavlink parallax::flight parallax::tune)

# Point clouds through PCL, for the desktop app's 3D view (its own directory: PCL is found only there).
if(PARALLAX_BUILD_GUI AND NOT PARALLAX_FUZZ)
  add_subdirectory(cloud)
endif()
