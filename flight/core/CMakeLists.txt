# flight/core: the onboard module. C++17, no exceptions, no RTTI, no heap after init.
add_library(flight_core STATIC)
target_include_directories(flight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(flight_core PRIVATE -fno-exceptions -fno-rtti)
file(GLOB _core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
target_sources(flight_core PRIVATE ${_core_srcs})
swarm_warnings(flight_core)
# -O3 for Release/RelWithDebInfo (MinSizeRel keeps -Os for flash): at -O2 GCC 12's "very cheap" vectoriser leaves the int8 x int16 dot
# products scalar (they need an epilogue), which is ~4x slower on the actor's hot loop.
target_compile_options(flight_core PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
