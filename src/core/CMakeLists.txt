# core: the vocabulary every concern shares (samples, ticks, units, errors, option and JSON
# text readers, the rate-limited log)
target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/cli_args.cpp
  ${CMAKE_CURRENT_LIST_DIR}/json_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/option_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_main.cpp)
