# Compile options shared by every Parallax target. Link `parallax_options` (PRIVATE) instead of
# setting global flags.
add_library(parallax_options INTERFACE)
target_compile_features(parallax_options INTERFACE cxx_std_20)
set(CMAKE_CXX_EXTENSIONS OFF)
target_compile_options(parallax_options INTERFACE
  -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wno-missing-field-initializers
  # No fused multiply-add unless written (Highway's MulAdd): GCC contracts a*b+c by default where the target has
  # FMA (every arm64 CPU, not x86-64's baseline), and the drone's ARM build would then differ from the desk's x86
  # one in the last bits of every depth and fit (test parity.desk_run_fly compares them byte for byte).
  -ffp-contract=off
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>            # GCC 12 reports std::string concatenation falsely (GCC bug 105329)
  $<$<CXX_COMPILER_ID:GNU>:-Wno-dangling-pointer>)   # GCC 12 false positive inside yaml-cpp 0.7 node headers
if(PARALLAX_WERROR)
  target_compile_options(parallax_options INTERFACE -Werror)
endif()
if(PARALLAX_SANITIZE)
  target_compile_options(parallax_options INTERFACE -fsanitize=${PARALLAX_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(parallax_options INTERFACE -fsanitize=${PARALLAX_SANITIZE})
endif()
