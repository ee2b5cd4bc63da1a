pm_module(octree DEPENDS core geometry surface)
