pm_module(mesh DEPENDS core geometry)
