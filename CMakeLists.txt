cmake_minimum_required(VERSION 3.18)
project(scuttle VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SCUTTLE_SANITIZE "Build with ASan + UBSan" OFF)
option(SCUTTLE_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(SCUTTLE_PYTHON "Build the CPython extension" ON)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
find_package(embree 3 REQUIRED)
find_path(JSMN_INCLUDE_DIR jsmn.h REQUIRED)

add_compile_options(-Wall -Wextra)
# no errno from the math functions: sqrt and friends inline; results are bit for bit the same
add_compile_options(-fno-math-errno)
# link-time optimisation for release builds: the adapters' small accessors inline across files
# (the golden determinism hash is the same with and without it)
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT SCUTTLE_SANITIZE AND NOT SCUTTLE_FUZZ)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT SCUTTLE_IPO OUTPUT SCUTTLE_IPO_ERROR LANGUAGES C)
  if(SCUTTLE_IPO)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "scuttle: building without link-time optimisation: ${SCUTTLE_IPO_ERROR}")
  endif()
endif()
if(SCUTTLE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# the core library: one public header per module, private code under csrc/src
file(GLOB SCUTTLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/csrc/src/*.c)
add_library(scuttle STATIC ${SCUTTLE_SOURCES})
set_target_properties(scuttle PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(scuttle PUBLIC ${CMAKE_SOURCE_DIR}/csrc/include
                                   PRIVATE ${CMAKE_SOURCE_DIR}/csrc/src ${JSMN_INCLUDE_DIR})
target_compile_definitions(scuttle PRIVATE dDOUBLE JSMN_STRICT JSMN_PARENT_LINKS
                           SCUTTLE_VERSION="${PROJECT_VERSION}")
target_link_libraries(scuttle PUBLIC PkgConfig::ODE PkgConfig::LIBXML2 embree m)

# the CPython extension, built against the Python that Debian's Blender runs
if(SCUTTLE_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Development.Module)
  Python3_add_library(_scuttle MODULE ${CMAKE_SOURCE_DIR}/csrc/python/module.c WITH_SOABI)
  target_link_libraries(_scuttle PRIVATE scuttle)
  set_target_properties(_scuttle PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/addon/scuttle)
endif()

# C tests: every tests/c/test_*.c is one ctest named after its file
enable_testing()
file(GLOB SCUTTLE_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/c/test_*.c)
foreach(test_source ${SCUTTLE_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source} ${CMAKE_SOURCE_DIR}/tests/c/testing.c
                              ${CMAKE_SOURCE_DIR}/tests/c/scenes.c)
  target_include_directories(${test_name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/c)
  target_link_libraries(${test_name} PRIVATE scuttle)
  target_compile_definitions(${test_name} PRIVATE
                             SCUTTLE_BUILD_KEY="${CMAKE_C_COMPILER_ID}-${CMAKE_BUILD_TYPE}")
  add_test(NAME ${test_name} COMMAND ${test_name} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${test_name} PROPERTIES ENVIRONMENT "SCUTTLE_ROOT=${CMAKE_SOURCE_DIR}")
  # test_open_*: acceptance tests not met yet, run and reported by label, never gating
  if(test_name MATCHES "^test_open_")
    set_tests_properties(${test_name} PROPERTIES LABELS open)
  endif()
endforeach()

# benchmarks: built, never run as tests
file(GLOB SCUTTLE_BENCHES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/bench/bench_*.c)
foreach(bench_source ${SCUTTLE_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source} ${CMAKE_SOURCE_DIR}/tests/c/testing.c
                               ${CMAKE_SOURCE_DIR}/tests/c/scenes.c)
  target_include_directories(${bench_name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/c)
  target_link_libraries(${bench_name} PRIVATE scuttle)
endforeach()

# fuzzers: libFuzzer targets for both loaders
if(SCUTTLE_FUZZ)
  file(GLOB SCUTTLE_FUZZERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.c)
  foreach(fuzz_source ${SCUTTLE_FUZZERS})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(${fuzz_name} ${fuzz_source})
    target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${fuzz_name} PRIVATE scuttle)
  endforeach()
endif()
