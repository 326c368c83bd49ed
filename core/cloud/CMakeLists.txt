# The only directory that finds PCL. VTK is hidden from PCLConfig here (it would otherwise pull VTK and Qt
# into the link interface and fail to generate, see ../shared/docs/stack.md section 6); only cloud.cpp
# includes PCL headers. Used by the desktop app and its tests, never by the headless engine.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
set(VTK_FOUND OFF)
find_package(PCL 1.13 REQUIRED COMPONENTS common filters io)
add_library(parallax_cloud STATIC cloud.cpp)
add_library(parallax::cloud ALIAS parallax_cloud)
target_include_directories(parallax_cloud PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(parallax_cloud PUBLIC parallax::base opencv_core PRIVATE parallax_options opencv_imgproc pcl_common pcl_filters pcl_io)
