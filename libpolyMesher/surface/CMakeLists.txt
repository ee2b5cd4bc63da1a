pm_module(surface DEPENDS core geometry LIBS OpenMeshCore)
