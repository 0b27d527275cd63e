# vins_add_gtest(<target> <sources...> [LIBRARIES <libs...>])
# A catkin gtest with gtest_main linked and VINS_SHARED_DATA_DIR / VINS_REPO_DIR compiled in,
# so tests can read the real EuRoC material (they skip with a message when it is absent).
function(vins_add_gtest target)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBRARIES" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  catkin_add_gtest(${target} ${ARG_UNPARSED_ARGUMENTS} TIMEOUT ${ARG_TIMEOUT})
  if(TARGET ${target})
    target_link_libraries(${target} ${ARG_LIBRARIES} gtest_main)
    target_include_directories(${target} PRIVATE ${VINS_REPO_DIR}/support_files/test_utils)
    target_compile_definitions(${target} PRIVATE
      VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}"
      VINS_REPO_DIR="${VINS_REPO_DIR}")
  endif()
endfunction()

# vins_add_pytest(<name> <test file or folder>)
# Runs pytest from the project's venv (made by setup.sh: evo, numpy<2, Debian's rosbag/cv2) and
# records JUnit XML where catkin_test_results finds it.
if(DEFINED ENV{VINS_VENV})
  set(_vins_default_python "$ENV{VINS_VENV}/bin/python")
else()
  set(_vins_default_python "${CMAKE_CURRENT_LIST_DIR}/../../.venv/bin/python")
endif()
get_filename_component(_vins_default_python "${_vins_default_python}" ABSOLUTE)
set(VINS_PYTHON "${_vins_default_python}" CACHE FILEPATH "Python of the project's venv (setup.sh)")

function(vins_add_pytest name path)
  set(xunit "pytest-${name}.xml")
  # catkin's run_tests.py takes each COMMAND list item as a separate shell command: pass one string.
  catkin_run_tests_target(pytest ${name} ${xunit}
    COMMAND "\"${VINS_PYTHON}\" -m pytest -s -v -p no:cacheprovider \"${path}\" --junitxml=\"${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${xunit}\""
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()
