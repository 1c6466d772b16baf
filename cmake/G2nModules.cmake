# g2n_add_module(name DEPS ...): static library g2n_<name> from src/<name>/*.cpp,
# public headers in include/g2n/<name>/. A module may add its own third-party links
# in src/<name>/module.cmake (the target is g2n_${G2N_MODULE}).
set(G2N_MODULE_TARGETS "" CACHE INTERNAL "")

function(g2n_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  set(target g2n_${name})
  if(srcs)
    add_library(${target} STATIC ${srcs})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${target} PRIVATE g2n_warnings PUBLIC g2n_sanitize Eigen3::Eigen)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    # Header-only until the module has sources.
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE g2n_sanitize Eigen3::Eigen)
  endif()
  foreach(dep ${ARG_DEPS})
    if(srcs)
      target_link_libraries(${target} PUBLIC g2n_${dep})
    else()
      target_link_libraries(${target} INTERFACE g2n_${dep})
    endif()
  endforeach()
  add_library(g2n::${name} ALIAS ${target})
  set(G2N_MODULE ${name})
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${name}/module.cmake)
    include(${PROJECT_SOURCE_DIR}/src/${name}/module.cmake)
  endif()
  set(G2N_MODULE_TARGETS ${G2N_MODULE_TARGETS} ${target} CACHE INTERNAL "")
endfunction()

# g2n_add_test_module(name LIBS ...): one GoogleTest binary test_<name> from tests/<name>/*.cpp.
function(g2n_add_test_module name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${name}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  set(target test_${name})
  add_executable(${target} ${srcs})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${target} PRIVATE g2n_${name} g2n_test_support ${ARG_LIBS}
                                          GTest::gtest GTest::gtest_main GTest::gmock g2n_warnings)
  target_compile_definitions(${target} PRIVATE
    G2N_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    G2N_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    G2N_BINARY_DIR="${CMAKE_BINARY_DIR}")
  include(GoogleTest)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${name})
endfunction()
