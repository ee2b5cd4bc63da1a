pm_module(quality DEPENDS core geometry mesh)
