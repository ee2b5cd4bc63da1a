pm_module(fitting DEPENDS core geometry mesh quality surface morph)
