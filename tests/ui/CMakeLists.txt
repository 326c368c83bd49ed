# Qt Test GUI tests, run under a virtual X display (QVTKOpenGLNativeWidget needs a real GL context).
add_executable(test_ui test_main_window.cpp)
set_target_properties(test_ui PROPERTIES AUTOMOC ON)
target_link_libraries(test_ui PRIVATE parallax::ui Qt5::Test parallax_options)
target_compile_definitions(test_ui PRIVATE PARALLAX_UI_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
                                           PARALLAX_SHARED_DATA="${PARALLAX_SHARED_DATA}"
                                           PARALLAX_DRI_DIR="/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME ui.main_window COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:test_ui>)
set_tests_properties(ui.main_window PROPERTIES TIMEOUT 300 LABELS gui)
