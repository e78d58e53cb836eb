target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/input_monitor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/resampler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/timeline_guard.cpp
  ${CMAKE_CURRENT_LIST_DIR}/device_pipeline.cpp)
