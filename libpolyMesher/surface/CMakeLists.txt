pm_module(surface DEPENDS core geometry mesh LIBS OpenMeshCore)
