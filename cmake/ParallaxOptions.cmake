# Compile options shared by every Parallax target. Link `parallax_options` (PRIVATE) instead of
# setting global flags.
add_library(parallax_options INTERFACE)
target_compile_features(parallax_options INTERFACE cxx_std_20)
set(CMAKE_CXX_EXTENSIONS OFF)
target_compile_options(parallax_options INTERFACE
  -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wno-missing-field-initializers
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>            # GCC 12 reports std::string concatenation falsely (GCC bug 105329)
  $<$<CXX_COMPILER_ID:GNU>:-Wno-dangling-pointer>)   # GCC 12 false positive inside yaml-cpp 0.7 node headers
if(PARALLAX_WERROR)
  target_compile_options(parallax_options INTERFACE -Werror)
endif()
if(PARALLAX_SANITIZE)
  target_compile_options(parallax_options INTERFACE -fsanitize=${PARALLAX_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(parallax_options INTERFACE -fsanitize=${PARALLAX_SANITIZE})
endif()
