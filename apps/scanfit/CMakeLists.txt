add_executable(scanfit_cli
  main.cpp
  common.cpp
  command_info.cpp
  command_generate.cpp
  command_smooth.cpp
  command_analyze.cpp
  command_segment.cpp
  command_fit.cpp
  command_stitch.cpp
  command_pipeline.cpp
  command_render.cpp
  command_compare.cpp
  command_reconstruct.cpp
  command_export.cpp
  command_view.cpp)
set_target_properties(scanfit_cli PROPERTIES OUTPUT_NAME scanfit)
target_link_libraries(scanfit_cli PRIVATE scanfit CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json scanfit_warnings)
