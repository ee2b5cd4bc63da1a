# Modules in pipeline order: each depends only on modules listed before it.
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(mesh)
add_subdirectory(quality)
add_subdirectory(surface)
add_subdirectory(octree)
add_subdirectory(template)
add_subdirectory(dual)
add_subdirectory(morph)
add_subdirectory(fitting)
add_subdirectory(layers)
add_subdirectory(workflow)

if(POLYMESHER_FUZZ)
  # The fuzz build makes only the fuzzers, each over the module it drives.
  return()
endif()

# The one shared library, from the objects the module archives are made of (compiled
# once, position-independent).
get_property(archives GLOBAL PROPERTY PM_MODULE_ARCHIVES)
set(objects)
foreach(a IN LISTS archives)
  list(APPEND objects $<TARGET_OBJECTS:${a}>)
endforeach()
add_library(libpolyMesher SHARED version.cpp ${objects})
add_dependencies(libpolyMesher ${archives})
set_target_properties(libpolyMesher PROPERTIES OUTPUT_NAME polyMesher VERSION ${PROJECT_VERSION})
target_include_directories(libpolyMesher PUBLIC ${PROJECT_SOURCE_DIR}/libpolyMesher)
target_link_libraries(libpolyMesher
  PUBLIC Eigen3::Eigen TBB::tbb ZLIB::ZLIB OpenMeshCore Threads::Threads)
