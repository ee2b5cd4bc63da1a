# pm_module(<name> [DEPENDS <modules>...] [LIBS <targets>...])
# One static library pm_<name> per directory of libpolyMesher/, from every .cpp in it.
# The shared libpolyMesher is the union of these; unit tests link only the module
# they test (and what it depends on), so a module builds and tests on its own.
function(pm_module name)
  cmake_parse_arguments(ARG "" "" "DEPENDS;LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  set(deps)
  foreach(d IN LISTS ARG_DEPENDS)
    list(APPEND deps pm_${d})
  endforeach()
  if(sources)
    add_library(pm_${name} STATIC ${sources})
    target_include_directories(pm_${name} PUBLIC ${PROJECT_SOURCE_DIR}/libpolyMesher)
    target_link_libraries(pm_${name} PUBLIC ${deps} ${ARG_LIBS})
    set_property(GLOBAL APPEND PROPERTY PM_MODULE_ARCHIVES pm_${name})
  else()
    # A module with headers only so far.
    add_library(pm_${name} INTERFACE)
    target_include_directories(pm_${name} INTERFACE ${PROJECT_SOURCE_DIR}/libpolyMesher)
    target_link_libraries(pm_${name} INTERFACE ${deps} ${ARG_LIBS})
  endif()
endfunction()
