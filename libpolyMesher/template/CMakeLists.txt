pm_module(template DEPENDS core geometry mesh octree)
