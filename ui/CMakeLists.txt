# The desktop UI: Qt5 widgets and the VTK 3D view. The only layer that includes <Q...>; VTK and PCL stay in views3d/ and core/cloud.
add_library(parallax_ui STATIC
  engine/engine_bridge.cpp engine/engine_bridge.hpp
  views2d/mat_qimage.cpp views2d/mat_qimage.hpp
  views2d/image_view.cpp views2d/image_view.hpp
  views2d/stage_images.cpp views2d/stage_images.hpp
  views2d/plot_axes.cpp views2d/plot_axes.hpp
  views2d/top_down_view.cpp views2d/top_down_view.hpp
  views2d/performance_view.cpp views2d/performance_view.hpp
  views2d/flight_link_view.cpp views2d/flight_link_view.hpp
  views2d/compare_view.cpp views2d/compare_view.hpp
  views2d/timeline.cpp views2d/timeline.hpp
  widgets/flow_layout.cpp widgets/flow_layout.hpp
  widgets/elided_label.cpp widgets/elided_label.hpp
  views3d/scene_view.cpp views3d/scene_view.hpp
  calib/self_mask_editor.cpp calib/self_mask_editor.hpp
  sources/open_source_dialog.cpp sources/open_source_dialog.hpp
  params/parameter_panel.cpp params/parameter_panel.hpp
  params/presets.cpp params/presets.hpp ${PROJECT_SOURCE_DIR}/resources/presets/presets.qrc
  tune/tune_panel.cpp tune/tune_panel.hpp
  main_window/main_window.cpp main_window/main_window.hpp main_window/file_actions.cpp
  main_window/message_log.cpp main_window/message_log.hpp)
add_library(parallax::ui ALIAS parallax_ui)
set_target_properties(parallax_ui PROPERTIES AUTOMOC ON AUTORCC ON)  # AUTORCC: the shipped presets
target_include_directories(parallax_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(parallax_ui PUBLIC QT_NO_KEYWORDS PRIVATE PARALLAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")  # Help's docs in a source build
target_link_libraries(parallax_ui PUBLIC parallax::core Qt5::Widgets
  PRIVATE parallax_options opencv_imgproc parallax::cloud Qt5::Concurrent
          VTK::GUISupportQt VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingAnnotation
          VTK::FiltersSources VTK::CommonDataModel VTK::RenderingCore)
# VTK's object factories (OpenGL render window, interactor styles, fonts) for every target that renders.
vtk_module_autoinit(TARGETS parallax_ui MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType)
