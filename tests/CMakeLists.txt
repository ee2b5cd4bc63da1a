# tests/<module>/*.cpp: GoogleTest unit tests of one library module, linked against
# that module only. tests/integration/*.cpp: whole utilities on real cases.
# tests/fuzz/fuzz_<name>.cpp: libFuzzer targets (POLYMESHER_FUZZ=ON, clang).
include(GoogleTest)

set(PM_TEST_MODULES core geometry mesh quality surface octree template dual morph fitting layers workflow)
set(PM_SOURCE_DIR ${PROJECT_SOURCE_DIR})
set(PM_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared)

if(POLYMESHER_TESTS)
  find_package(GTest REQUIRED)
  foreach(module IN LISTS PM_TEST_MODULES)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
    if(sources)
      add_executable(test_${module} ${sources})
      target_link_libraries(test_${module} PRIVATE pm_${module} GTest::gtest GTest::gtest_main)
      target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${module} PRIVATE
        PM_SOURCE_DIR="${PM_SOURCE_DIR}" PM_SHARED_DIR="${PM_SHARED_DIR}"
        PM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
      gtest_discover_tests(test_${module} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
        DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
    endif()
  endforeach()

  file(GLOB integrationSources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
  if(integrationSources)
    add_executable(test_integration ${integrationSources})
    target_link_libraries(test_integration PRIVATE libpolyMesher GTest::gtest GTest::gtest_main)
    target_include_directories(test_integration PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_integration PRIVATE
      PM_SOURCE_DIR="${PM_SOURCE_DIR}" PM_SHARED_DIR="${PM_SHARED_DIR}"
      PM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    if(PM_UTILITIES)
      add_dependencies(test_integration ${PM_UTILITIES})
    endif()
    gtest_discover_tests(test_integration WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 900)
  endif()
endif()

if(POLYMESHER_FUZZ)
  set(PM_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzzer runs under ctest")
  file(GLOB fuzzSources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  add_custom_target(fuzzers)
  foreach(src IN LISTS fuzzSources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    add_dependencies(fuzzers ${name})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    # Each fuzzer links only the module it drives: fuzz_<module>_* or a known name.
    set(module surface)
    if(name STREQUAL "fuzz_dictionary")
      set(module core)
    elseif(name STREQUAL "fuzz_polyMesh")
      set(module mesh)
    endif()
    target_link_libraries(${name} PRIVATE pm_${module})
    # New inputs go to the build tree; the committed seeds stay as they are.
    set(workCorpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
    file(MAKE_DIRECTORY ${workCorpus})
    set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
    if(NOT EXISTS ${seeds})
      set(seeds)
    endif()
    add_test(NAME ${name}
      COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
        $<TARGET_FILE:${name}> -max_total_time=${PM_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
        -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}- ${workCorpus} ${seeds})
    set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endforeach()
endif()
