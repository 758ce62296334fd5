# swarm_warnings(target): the project's warning set, applied per target.
function(swarm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wcast-align -Wnull-dereference -Wdouble-promotion)
endfunction()
