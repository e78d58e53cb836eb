# Wire-protocol decoders, encoders and layout loading (src/protocol/).
target_sources(imucal_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bag_options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/can_bits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/can_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/can_encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/can_layout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/can_signal_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/candump_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/chunk_decompressor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/crc32.cpp
  ${CMAKE_CURRENT_LIST_DIR}/candump_record.cpp
  ${CMAKE_CURRENT_LIST_DIR}/csv_line_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_batch_sampler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_catalog.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_text_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dataflash_text_record.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decoder_counters.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hid_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hid_encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hid_layout.cpp
  ${CMAKE_CURRENT_LIST_DIR}/layout_lookup.cpp
  ${CMAKE_CURRENT_LIST_DIR}/line_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_framer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_link_messages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_param_messages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_link_tally.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_message_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_messages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mavlink_options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mcap_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/physical_unit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/protocol_table.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rosbag_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ros_messages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ros_topics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sony_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stream_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tlog_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ulog_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ulog_formats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ulog_options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_commands.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_encoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_options.cpp
  ${CMAKE_CURRENT_LIST_DIR}/witmotion_record_decoder.cpp
)

# Where layout files are looked up by name (see src/protocol/layout_lookup.hpp):
# installed data first, then this source tree, so that a build runs in place.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/layout_lookup.cpp
  DIRECTORY ${PROJECT_SOURCE_DIR}/src
  PROPERTIES COMPILE_DEFINITIONS
  "IMUCAL_PROTOCOLS_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/imucal/protocols\";IMUCAL_PROTOCOLS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/protocols\"")

install(DIRECTORY ${PROJECT_SOURCE_DIR}/protocols/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/imucal/protocols
  FILES_MATCHING PATTERN "*.json" PATTERN "*.md")
