pm_module(dual DEPENDS core geometry mesh)
