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
    target_compile_definitions(${target} PRIVATE
      VINS_SHARED_DATA_DIR="${VINS_SHARED_DATA_DIR}"
      VINS_REPO_DIR="${VINS_REPO_DIR}")
  endif()
endfunction()
