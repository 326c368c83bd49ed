cmake_minimum_required(VERSION 3.25)
project(parallax VERSION 0.1.0 LANGUAGES C CXX)  # C is required by VTK 9.1's MPI dependency

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PARALLAX_WERROR "Treat compiler warnings as errors" OFF)
option(PARALLAX_BUILD_GUI "Build the Qt desktop application" ON)
option(PARALLAX_BUILD_TESTS "Build the test suite" ON)
option(PARALLAX_SANITIZE "Sanitizers to enable (address,undefined | thread)" "")
option(PARALLAX_FUZZ "Build only the libFuzzer targets (clang; see docs/fuzzing.md)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(cmake/ParallaxOptions.cmake)

# Every non-PCL package is found once, here: imported targets are directory-scoped.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio features2d ximgproc)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(hwy 1.0 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Threads REQUIRED)
if(PARALLAX_BUILD_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Concurrent Test)
  # VTK for the 3D view; found here, at the top, so vtk_module_autoinit sees its targets (stack.md pitfall 3).
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel FiltersSources RenderingCore RenderingOpenGL2 InteractionStyle
    RenderingFreeType RenderingAnnotation GUISupportQt)
endif()

enable_testing()

add_subdirectory(core)
add_subdirectory(app/cli)
if(PARALLAX_BUILD_GUI)
  add_subdirectory(ui)
  add_subdirectory(app/gui)
endif()
if(NOT PARALLAX_FUZZ)
  include(packaging/Packaging.cmake)
endif()

if(PARALLAX_FUZZ)
  add_subdirectory(tests/fuzz)
elseif(PARALLAX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
