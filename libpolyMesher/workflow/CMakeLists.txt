pm_module(workflow DEPENDS core geometry mesh quality surface octree template dual morph fitting layers)
