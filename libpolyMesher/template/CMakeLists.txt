#Uses only the OctreeLeaves.hpp header of the octree module(no octree code), so it
#does not link pm_octree(and through it pm_surface).
pm_module(template DEPENDS core geometry mesh)
