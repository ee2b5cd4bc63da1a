pm_module(morph DEPENDS core geometry mesh dual)
