# reliability: faults, load and bad input, bounded in time
foreach(name test_unplug_cycles test_state_power_loss)
  imucal_add_test(${name} ${CMAKE_CURRENT_LIST_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE imucal::daemon)
endforeach()
target_link_libraries(test_unplug_cycles PRIVATE util)
