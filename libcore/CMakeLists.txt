# libcore: what every library shares: the exception root (InputError vs
# SystemError) and the invariant check.
softgrasp_add_library(core SOURCES src/error.cpp)
