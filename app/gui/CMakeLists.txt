add_executable(parallax main.cpp)
target_link_libraries(parallax PRIVATE parallax::ui parallax_options)
target_compile_definitions(parallax PRIVATE PARALLAX_VERSION="${PROJECT_VERSION}")
