# parallax-cli: the headless engine. Links the core only (no Qt, VTK or PCL), so it builds on the drone.
add_executable(parallax-cli main.cpp progress.cpp cmd_run.cpp cmd_devices.cpp cmd_calibrate.cpp cmd_info.cpp
                            cmd_params.cpp cmd_sample.cpp cmd_eval.cpp cmd_bench.cpp cmd_export.cpp cmd_fly.cpp cmd_mavlink.cpp cmd_score.cpp cmd_tune.cpp cmd_sweep.cpp
                            stop_signal.cpp)
target_link_libraries(parallax-cli PRIVATE parallax::core CLI11::CLI11 hwy::hwy opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json parallax_options)
target_compile_definitions(parallax-cli PRIVATE PARALLAX_VERSION="${PROJECT_VERSION}")
