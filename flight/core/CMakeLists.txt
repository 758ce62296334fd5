# flight/core: the onboard module. C++17, no exceptions, no RTTI, no heap after init.
add_library(flight_core STATIC)
target_include_directories(flight_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(flight_core PRIVATE -fno-exceptions -fno-rtti)
file(GLOB _core_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
target_sources(flight_core PRIVATE ${_core_srcs})
swarm_warnings(flight_core)
