# The library's concerns form a stack (README "The layers"): every include goes down.
add_test(NAME layers.includes_go_down
  COMMAND ${IMUCAL_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layers.includes_go_down PROPERTIES LABELS layers)
