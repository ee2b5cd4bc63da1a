# bench/<name>/CMakeLists.txt: benchmark drivers (executables); the scripts beside
# them run those and the reference tools on the same input.
file(GLOB benchDirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS benchDirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
